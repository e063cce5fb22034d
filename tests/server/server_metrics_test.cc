// ServerMetrics' /metrics endpoint in a process with a large static TLS, as
// posestream-server has wherever OpenCV's LAPACK is OpenBLAS (Debian 12's
// python3-matplotlib -> scipy pulls in libopenblas0-pthread, and then
// liblapack.so.3 is OpenBLAS, with 60 KiB of TLS). glibc takes each thread's
// static TLS out of that thread's stack: prometheus-cpp's Exposer runs civetweb,
// whose threads Debian gives a fixed 100 KiB stack, and a scrape overflowed
// what was left (SIGSEGV in mg_printf, the container's server on its first
// scrape).
#include "server/server_metrics.h"

#include <gtest/gtest.h>

#include <string>

#include "absl/strings/str_cat.h"
#include "tests/server/loopback_http.h"

// OpenBLAS 0.3.21's PT_TLS is 60 KiB; 12 KiB more because the container's
// server had 68 KiB of static TLS in all. With this much civetweb's threads
// overflow on the first scrape whatever else the test loads.
thread_local char emulated_openblas_tls[72 * 1024];

namespace posestream::server {
namespace {

TEST(ServerMetricsTest, ServesWithLargeStaticTls) {
  emulated_openblas_tls[0] = 1;  // Used, so that no linker drops it.
  absl::StatusOr<std::unique_ptr<ServerMetrics>> m =
      ServerMetrics::Create("127.0.0.1:0");
  ASSERT_TRUE(m.ok()) << m.status();
  (*m)->RecordUnauthenticated();
  ASSERT_GT((*m)->port(), 0);
  for (const char* version : {"HTTP/1.0", "HTTP/1.1"}) {
    const std::string http =
        LoopbackHttp((*m)->port(), absl::StrCat("GET /metrics ", version,
                                        "\r\nHost: localhost\r\n"
                                        "Connection: close\r\n\r\n"));
    EXPECT_NE(http.find(" 200 OK\r\n"), std::string::npos) << http;
    EXPECT_NE(http.find("posestream_unauthenticated_calls_total 1"),
              std::string::npos)
        << http;
    EXPECT_NE(http.find("text/plain; version=0.0.4"), std::string::npos)
        << http.substr(0, 300);
  }
}

TEST(ServerMetricsTest, PortInUseIsUnavailable) {
  absl::StatusOr<std::unique_ptr<ServerMetrics>> first =
      ServerMetrics::Create("127.0.0.1:0");
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<std::unique_ptr<ServerMetrics>> second =
      ServerMetrics::Create(absl::StrCat("127.0.0.1:", (*first)->port()));
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable)
      << second.status();
}

}  // namespace
}  // namespace posestream::server
