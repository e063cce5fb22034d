// Faults a service meets: a client that never reads its answers, thousands of
// sessions created and closed, and more concurrent creates than the limit.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "server/tracker_server.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

using Clock = std::chrono::steady_clock;

// Resident memory of this process, MB.
double ResidentMb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      double kb;
      status >> kb;
      return kb / 1024;
    }
  }
  return 0;
}

class FaultTest : public LocalServiceTest {
 protected:
  grpc::Status Create(const v1::CreateSessionRequest& r) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(30));
    v1::Session s;
    return stub_->CreateSession(&ctx, r, &s);
  }
  grpc::Status CloseSession(const std::string& id) {
    grpc::ClientContext ctx;
    v1::CloseSessionRequest r;
    r.set_session_id(id);
    v1::Session s;
    return stub_->CloseSession(&ctx, r, &s);
  }
  // A light session: one background frame, few particles.
  static v1::CreateSessionRequest Light(const std::string& id) {
    v1::CreateSessionRequest r = Request(id, 10);
    while (r.background_jpeg_size() > 1)
      r.mutable_background_jpeg()->RemoveLast();
    return r;
  }
};

TEST_F(FaultTest, AClientThatNeverReadsIsBoundedAndStallsNoOne) {
  StartLocalService();
  ASSERT_TRUE(Create(Light("stalled")).ok());
  ASSERT_TRUE(Create(Request("healthy")).ok());
  // The stalled client writes frames as fast as flow control lets it and
  // never reads an answer. Its frames are not JPEGs: each is answered at once
  // (with an error), so its unread answers fill the window in seconds even
  // in a sanitizer build.
  grpc::ClientContext stalled_ctx;
  stalled_ctx.AddMetadata("x-session-id", "stalled");
  auto stalled = stub_->Track(&stalled_ctx);
  std::atomic<int> written{0};
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int f = 0; f < 10000000 && !stop; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg("not a JPEG");
      if (!stalled->Write(frame)) break;
      ++written;
    }
  });
  // Meanwhile another session is served at its usual pace.
  grpc::ClientContext ctx;
  ctx.AddMetadata("x-session-id", "healthy");
  auto healthy = stub_->Track(&ctx);
  double worst_ms = 0;
  for (int f = 0; f < 40; ++f) {
    v1::Frame frame;
    frame.set_frame_index(f);
    frame.set_jpeg(TestData().frames[f]);
    const auto t0 = Clock::now();
    ASSERT_TRUE(healthy->Write(frame));
    v1::PoseEstimate e;
    ASSERT_TRUE(healthy->Read(&e));
    EXPECT_FALSE(e.has_error());
    worst_ms = std::max(
        worst_ms,
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  healthy->WritesDone();
  EXPECT_TRUE(healthy->Finish().ok());
  // The server stops reading a stream while two of its frames wait and stops
  // tracking while one answer waits for the wire, so once the unread answers
  // fill the stream's flow-control window the stream stops: what the server
  // holds for it is bounded however long the client stalls.
  int accepted = written;
  const auto give_up = Clock::now() + TestDeadline(60);
  for (;;) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    if (written == accepted || Clock::now() > give_up) break;
    accepted = written;
  }
  EXPECT_EQ(written.load(), accepted)
      << "writes still flowing after the deadline";
  EXPECT_LT(accepted, 5000000);  // a few MB of frames and answers held
  // A latency bound means nothing at a sanitizer's speed (there, one
  // connection's transport falls minutes behind the flood); the normal build
  // holds it.
  if (TestTimeScale() == 1) {
    EXPECT_LT(worst_ms, 1000);
  }
  std::printf(
      "stalled client got %d frames onto the wire; healthy worst %.1f ms\n",
      accepted, worst_ms);
  stop = true;
  stalled_ctx.TryCancel();
  writer.join();
  stalled->Finish();
}

TEST_F(FaultTest, SessionChurnReturnsMemoryAndLeaksNoSession) {
  StartLocalService();
  const std::string& frame = TestData().frames[0];
  auto cycle = [&](int i) {
    const std::string id = "churn-" + std::to_string(i);
    ASSERT_TRUE(Create(Light(id)).ok());
    grpc::ClientContext ctx;
    ctx.AddMetadata("x-session-id", id);
    auto rw = stub_->Track(&ctx);
    v1::Frame f;
    f.set_frame_index(0);
    f.set_jpeg(frame);
    ASSERT_TRUE(rw->Write(f));
    v1::PoseEstimate e;
    ASSERT_TRUE(rw->Read(&e));
    rw->WritesDone();
    ASSERT_TRUE(rw->Finish().ok());
    // The stream's end reaches the server asynchronously; Close does not
    // wait for it.
    ASSERT_TRUE(CloseSession(id).ok());
  };
  for (int i = 0; i < 100; ++i) cycle(i);  // warm-up: allocator, channel
  const double baseline = ResidentMb();
  const auto t0 = Clock::now();
  // CTest runs 300 (each cycle learns a 640x480 background: about 50 ms);
  // docs/RELIABILITY.md reports a run with POSESTREAM_CHURN_CYCLES=3000.
  const char* env = std::getenv("POSESTREAM_CHURN_CYCLES");
  const int cycles = env ? std::atoi(env) : 300;
  for (int i = 100; i < 100 + cycles; ++i) cycle(i);
  const double after = ResidentMb();
  const double seconds =
      std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(server_->sessions().active_sessions(), 0);
  EXPECT_LT(after - baseline, 20.0)
      << "baseline " << baseline << " MB, after " << after << " MB";
  std::printf("%d create/track/close cycles in %.1f s; RSS %.1f -> %.1f MB\n",
              cycles, seconds, baseline, after);
}

TEST_F(FaultTest, OverloadPastTheSessionLimitIsOnlyResourceExhausted) {
  TrackerServer::Options o;
  o.sessions.max_sessions = 4;
  StartLocalService(o);
  std::vector<std::thread> clients;
  std::atomic<int> ok{0}, exhausted{0}, other{0};
  for (int i = 0; i < 24; ++i) {
    clients.emplace_back([&, i] {
      const grpc::Status s = Create(Light("over-" + std::to_string(i)));
      if (s.ok()) {
        ++ok;
      } else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
        ++exhausted;
      } else {
        ++other;
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(ok.load(), 4);
  EXPECT_EQ(exhausted.load(), 20);
  EXPECT_EQ(other.load(), 0);
  EXPECT_EQ(server_->sessions().active_sessions(), 4);
}

}  // namespace
}  // namespace posestream::server
