// The Grafana dashboard (deploy/grafana/posestream.json) against a running
// server: every metric its PromQL names must be in /metrics, or its panel
// would stay empty without an error. tests/server/dashboard_metrics.py finds
// the names; this test makes a server whose labelled series exist (frames
// tracked, one refused) and hands it what the server serves.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "server/tracker_server.h"
#include "tests/server/loopback_http.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

const std::string kScript =
    POSESTREAM_SOURCE_DIR "/tests/server/dashboard_metrics.py";
const std::string kDashboard =
    POSESTREAM_SOURCE_DIR "/deploy/grafana/posestream.json";

// GET http://127.0.0.1:port/metrics; the body, or "" on any failure.
std::string ScrapeMetrics(int port) {
  const std::string out = LoopbackGet(port, "/metrics");
  const size_t body = out.find("\r\n\r\n");
  return body == std::string::npos ? "" : out.substr(body + 4);
}

struct ScriptRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};
ScriptRun Python(const std::string& args) {
  ScriptRun r;
  FILE* p = popen(absl::StrCat("/usr/bin/python3 ", kScript, " ", args,
                               " 2>&1")
                      .c_str(),
                  "r");
  if (p == nullptr) return r;
  char buf[1024];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       absl::StrCat("posestream_dashboard_test_", getpid(), "_", name))
          .string();
  std::ofstream(path) << text;
  return path;
}

class DashboardTest : public LocalServiceTest {
 protected:
  void SetUp() override {
    TrackerServer::Options o;
    o.metrics_address = "127.0.0.1:0";
    StartLocalService(o);
    grpc::ClientContext create;
    create.set_deadline(std::chrono::system_clock::now() + TestDeadline(30));
    v1::Session session;
    ASSERT_TRUE(
        stub_->CreateSession(&create, Request("dashboard"), &session).ok());
    grpc::ClientContext track;
    track.AddMetadata("x-session-id", session.session_id());
    track.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    auto stream = stub_->Track(&track);
    // Three frames tracked and one refused: the series labelled by stage,
    // track state and error reason exist only once something happened.
    const std::vector<std::string> jpegs = {
        TestData().frames[0], TestData().frames[1], "not a JPEG",
        TestData().frames[2]};
    int64_t index = 0;
    for (const std::string& jpeg : jpegs) {
      v1::Frame f;
      f.set_frame_index(index);
      f.set_jpeg(jpeg);
      ASSERT_TRUE(stream->Write(f));
      v1::PoseEstimate e;
      ASSERT_TRUE(stream->Read(&e));
      if (!e.has_error()) ++index;
    }
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
    metrics_ = ScrapeMetrics(server_->metrics_port());
    ASSERT_NE(metrics_.find("posestream_frames_total 3"), std::string::npos)
        << metrics_;
  }

  std::string metrics_;
};

TEST_F(DashboardTest, EveryMetricTheDashboardQueriesIsServed) {
  const ScriptRun names = Python(kDashboard);
  ASSERT_EQ(names.exit_code, 0) << names.output;
  // The extraction finds the histogram under its sample name, and the
  // metric every panel group is about.
  EXPECT_NE(names.output.find("posestream_stage_latency_seconds_bucket\n"),
            std::string::npos)
      << names.output;
  EXPECT_NE(names.output.find("process_resident_memory_bytes\n"),
            std::string::npos)
      << names.output;
  const std::string metrics = WriteTemp("metrics.txt", metrics_);
  const ScriptRun check = Python(absl::StrCat(kDashboard, " --metrics ", metrics));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  std::filesystem::remove(metrics);
}

TEST_F(DashboardTest, AMetricTheServerDoesNotServeFails) {
  const std::string dashboard = WriteTemp(
      "bad.json",
      R"json({"panels": [{"targets": [
           {"expr": "sum by (stage) (rate(posestream_stage_latency_seconds_count[5m]))"},
           {"expr": "histogram_quantile(0.9, rate(posestream_no_such_seconds_bucket{stage=\"total\"}[$__rate_interval]))"}
         ]}]})json");
  const std::string metrics = WriteTemp("metrics.txt", metrics_);
  const ScriptRun check = Python(absl::StrCat(dashboard, " --metrics ", metrics));
  EXPECT_EQ(check.exit_code, 1) << check.output;
  EXPECT_NE(check.output.find("posestream_no_such_seconds_bucket is not in"),
            std::string::npos)
      << check.output;
  EXPECT_EQ(check.output.find("posestream_stage_latency_seconds_count is not"),
            std::string::npos)
      << check.output;
  std::filesystem::remove(dashboard);
  std::filesystem::remove(metrics);
}

}  // namespace
}  // namespace posestream::server
