// A short version of bench/hostile_soak.sh in-process: one client of every
// hostile behaviour (never reads, cancels mid-frame, floods maximum-size
// frames, churns sessions) under one identity, and a well-behaved identity
// beside them. No timing is asserted (the machine may be busy): what must hold
// is that the well-behaved session gets every answer, and the right ones, and
// that the server refuses the hostile identity by its limits and leaks nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "bench/hostile_clients.h"
#include "client/connection.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

namespace fs = std::filesystem;

class HostileClientsTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hostile_clients_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tokens") << "mallory 0123456789abcdef0123\n"
                                   << "alice fedcba9876543210ffff\n";
    std::ofstream(dir_ / "mallory.token") << "0123456789abcdef0123\n";
    std::ofstream(dir_ / "alice.token") << "fedcba9876543210ffff\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  client::ClientSecurity Token(const std::string& who) const {
    client::ClientSecurity s;
    s.auth_token_file = (dir_ / (who + ".token")).string();
    return s;
  }
  fs::path dir_;
};

// The value of one series in Prometheus text, 0 when absent.
double Series(const std::string& text, const std::string& series) {
  const size_t at = text.find("\n" + series + " ");
  return at == std::string::npos
             ? 0
             : std::atof(text.c_str() + at + series.size() + 2);
}

TEST_F(HostileClientsTest, WellBehavedSessionKeepsEveryAnswerBesideThem) {
  TrackerServer::Options o;
  o.address = "127.0.0.1:0";
  o.auth_token_file = (dir_ / "tokens").string();
  o.sessions.max_sessions = 8;
  // Mallory's non-reader, canceller and flooder hold 3; the churner gets one
  // more at a time and is refused the rest of each batch of 3.
  o.sessions.max_sessions_per_identity = 4;
  o.frame_quota.per_second = 20;
  o.sessions.jpeg.max_bytes = 256 << 10;
  o.max_message_bytes = 1 << 20;
  absl::StatusOr<std::unique_ptr<TrackerServer>> started =
      TrackerServer::Start(o, {{"walking", TestData().model}});
  ASSERT_TRUE(started.ok()) << started.status();
  std::unique_ptr<TrackerServer> server = std::move(*started);
  const std::string address = "127.0.0.1:" + std::to_string(server->port());

  bench::HostileClientsOptions h;
  h.server = address;
  h.non_reader_security = h.canceller_security = h.flooder_security =
      h.churner_security = Token("mallory");
  h.request = Request("unused", 10);
  h.frames = TestData().frames;
  h.non_readers = h.cancellers = h.flooders = h.churners = 1;
  h.non_reader_hold = absl::Seconds(3);
  h.max_frame_bytes = 256 << 10;
  h.duration = absl::Seconds(8 * TestTimeScale());
  absl::StatusOr<bench::HostileReport> report;
  std::thread hostile([&] { report = bench::RunHostileClients(h); });

  // Alice tracks 40 frames at most 10 a second (within her quota of 20) while
  // they run; every answer must be the offline tracker's.
  auto alice = std::move(*client::Connection::Open(address, Token("alice")));
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    alice->Prepare(&ctx, "alice-1");
    v1::Session s;
    const grpc::Status st =
        alice->tracker()->CreateSession(&ctx, Request("alice-1"), &s);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  auto offline = Offline();
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(120));
    alice->Prepare(&ctx, "alice-1");
    auto rw = alice->tracker()->Track(&ctx);
    for (int f = 0; f < 40; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg(TestData().frames[f]);
      ASSERT_TRUE(rw->Write(frame));
      v1::PoseEstimate e;
      ASSERT_TRUE(rw->Read(&e)) << "frame " << f;
      ExpectSame(e, *offline->ProcessJpeg(f, TestData().frames[f]));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    rw->WritesDone();
    const grpc::Status st = rw->Finish();
    EXPECT_TRUE(st.ok()) << st.error_message();
  }
  hostile.join();
  ASSERT_TRUE(report.ok()) << report.status();
  std::printf("%s", report->ToJson().c_str());
  auto& c = report->counts;
  // Every behaviour ran.
  EXPECT_GT(c["non_reader"]["frames written"], 0);
  EXPECT_GT(c["canceller"]["stream end CANCELLED"], 0);
  EXPECT_GT(c["flooder"]["frames written"], 0);
  EXPECT_GT(c["churner"]["create OK"], 0);
  // Mallory's limits bit: sessions beyond 4, frames beyond 20/s, creations
  // beyond the default rate.
  EXPECT_GT(c["churner"]["create RESOURCE_EXHAUSTED"], 0);
  const std::string text = server->metrics().Text();
  EXPECT_GT(Series(text, "posestream_limit_refusals_total{limit=\""
                         "max_sessions_per_identity\"}"),
            0)
      << text;
  EXPECT_GT(Series(text, "posestream_limit_refusals_total{limit=\""
                         "max_frames_per_second_per_identity\"}"),
            0);
  // The churner's creations beyond 2/s (the default) after its burst of 8.
  EXPECT_GT(Series(text,
                   "posestream_limit_refusals_total{limit=\""
                   "max_creates_per_second_per_identity\"}"),
            0)
      << text;
  // Every hostile session was closed by its client; Alice's is left.
  EXPECT_EQ(server->sessions().active_sessions(), 1);
  server->Shutdown(std::chrono::seconds(5));
}

}  // namespace
}  // namespace posestream::server
