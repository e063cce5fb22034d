// Session snapshots in a real redis-server (--snapshot_store): hand-over to
// another server, expiry with the session TTL, the owner kept, damaged and
// foreign values refused, and Redis going away mid-session and coming back.
// Skipped when redis-server is not installed.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "server/redis_snapshot_store.h"
#include "server/session_snapshot.h"
#include "server/tracker_server.h"
#include "tests/server/redis_server.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

using std::chrono::milliseconds;

constexpr char kPrefix[] = "test:snapshot:";
const std::string kAlice = "Bearer alice-token-0123456789";
const std::string kBob = "Bearer bob-token-9876543210ab";

// The value of a metric's series (e.g. `name{op="write"}`) in a text
// exposition; 0 when it is not there.
double MetricValue(const std::string& text, const std::string& series) {
  const std::size_t at = text.find("\n" + series + " ");
  if (at == std::string::npos) return 0;
  return std::stod(text.substr(at + series.size() + 2));
}

struct Replica {
  std::unique_ptr<TrackerServer> server;
  std::unique_ptr<v1::PoseTracker::Stub> stub;
  std::string Metrics() const { return server->metrics().Text(); }
};

class RedisSnapshotTest : public testing::Test {
 protected:
  void SetUp() override {
    if (RedisServer::Binary().empty()) {
      GTEST_SKIP() << "redis-server is not on PATH (Debian package "
                      "redis-server; scripts/setup installs it): the Redis "
                      "snapshot store is not tested";
    }
    ASSERT_TRUE(redis_.Start()) << "redis-server did not answer within 5 s";
  }

  // A replica of a fleet that shares the Redis store.
  TrackerServer::Options Options(int every_frames = 0) const {
    TrackerServer::Options o;
    o.address = "127.0.0.1:0";
    o.reap_interval = milliseconds(60000);
    o.sessions.snapshot_store = redis_.url();
    o.sessions.snapshot_key_prefix = kPrefix;
    o.sessions.snapshot_every_frames = every_frames;
    o.sessions.restore_on_start = false;
    o.sessions.snapshot_drain_timeout = milliseconds(3000);
    return o;
  }
  static Replica Start(const TrackerServer::Options& o) {
    absl::StatusOr<std::unique_ptr<TrackerServer>> s =
        TrackerServer::Start(o, {{"walking", TestData().model}});
    EXPECT_TRUE(s.ok()) << s.status();
    if (!s.ok()) return {};
    Replica r;
    r.server = std::move(*s);
    r.stub = v1::PoseTracker::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(r.server->port()),
        grpc::InsecureChannelCredentials()));
    return r;
  }
  static grpc::Status Create(Replica& r, const std::string& id,
                             const std::string& authorization = "") {
    grpc::ClientContext ctx;
    if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
    v1::Session s;
    return r.stub->CreateSession(&ctx, Request(id), &s);
  }
  static grpc::StatusCode Get(Replica& r, const std::string& id,
                              v1::Session* s,
                              const std::string& authorization = "") {
    grpc::ClientContext ctx;
    if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
    v1::GetSessionRequest request;
    request.set_session_id(id);
    return r.stub->GetSession(&ctx, request, s).error_code();
  }
  std::optional<std::string> Value(const std::string& id) {
    return redis_.Command({"GET", kPrefix + id});
  }
  // The last frame of the snapshot stored for `id`, or -2 when none decodes.
  int64_t StoredLastFrame(const std::string& id) {
    const std::optional<std::string> v = Value(id);
    if (!v) return -2;
    absl::StatusOr<snapshot::v1::SessionSnapshot> s = DecodeSnapshotFile(*v);
    return s.ok() ? s->last_frame_index() : -2;
  }

  RedisServer redis_;
};

TEST_F(RedisSnapshotTest, ADrainedSessionContinuesExactlyOnAnotherServer) {
  const std::vector<core::FrameResult> expected = UninterruptedResults(40);
  Replica a = Start(Options());
  Replica b = Start(Options());
  ASSERT_TRUE(a.server && b.server);
  ASSERT_TRUE(Create(a, "handed").ok());
  ASSERT_EQ(StreamFrames(*a.stub, "handed", 0, 20).size(), 20u);
  EXPECT_FALSE(Value("handed").has_value());  // only on drain (every_frames 0)
  a.server->Shutdown(milliseconds(1000));  // SIGTERM's path
  EXPECT_EQ(StoredLastFrame("handed"), 19);
  EXPECT_EQ(MetricValue(a.Metrics(), "posestream_snapshots_written_total"), 1);
  // The expiry is the session TTL (300 s by default).
  const int64_t pttl = std::stoll(*redis_.Command({"PTTL", kPrefix + std::string("handed")}));
  EXPECT_GT(pttl, 290000);
  EXPECT_LE(pttl, 300000);

  const std::vector<v1::PoseEstimate> after =
      StreamFrames(*b.stub, "handed", 20, 40);
  ASSERT_EQ(after.size(), 20u);
  for (int f = 20; f < 40; ++f) ExpectSame(after[f - 20], expected[f]);
  EXPECT_EQ(MetricValue(b.Metrics(), "posestream_snapshots_restored_total"), 1);
  // Taken in: the live session on b is the truth now.
  ASSERT_EQ(b.server->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_FALSE(Value("handed").has_value());
  v1::Session s;
  ASSERT_EQ(Get(b, "handed", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.frames_processed(), 40);
}

TEST_F(RedisSnapshotTest, ASnapshotExpiresWithTheSessionTtl) {
  TrackerServer::Options o = Options();
  o.sessions.session_ttl = milliseconds(1000);
  Replica a = Start(o);
  ASSERT_TRUE(a.server);
  ASSERT_TRUE(Create(a, "brief").ok());
  ASSERT_EQ(StreamFrames(*a.stub, "brief", 0, 3).size(), 3u);
  a.server->Shutdown(milliseconds(1000));
  const int64_t pttl =
      std::stoll(*redis_.Command({"PTTL", kPrefix + std::string("brief")}));
  EXPECT_GT(pttl, 0);
  EXPECT_LE(pttl, 1000);
  const auto deadline = std::chrono::steady_clock::now() + TestDeadline(5);
  while (Value("brief").has_value() &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(milliseconds(50));
  EXPECT_FALSE(Value("brief").has_value());
  Replica b = Start(o);
  ASSERT_TRUE(b.server);
  v1::Session s;
  EXPECT_EQ(Get(b, "brief", &s), grpc::StatusCode::NOT_FOUND);
}

TEST_F(RedisSnapshotTest, ARestoredSessionKeepsItsOwner) {
  const std::filesystem::path tokens =
      std::filesystem::temp_directory_path() /
      ("posestream_redis_tokens_" + std::to_string(getpid()));
  std::ofstream(tokens) << "alice alice-token-0123456789\n"
                        << "bob bob-token-9876543210ab\n";
  TrackerServer::Options o = Options();
  o.auth_token_file = tokens.string();
  Replica a = Start(o);
  Replica b = Start(o);
  ASSERT_TRUE(a.server && b.server);
  ASSERT_TRUE(Create(a, "alices", kAlice).ok());
  ASSERT_EQ(StreamFrames(*a.stub, "alices", 0, 5, kAlice).size(), 5u);
  a.server->Shutdown(milliseconds(1000));
  ASSERT_EQ(StoredLastFrame("alices"), 4);
  // Bob names the session first: it is restored, as Alice's, and stays
  // invisible to him.
  v1::Session s;
  EXPECT_EQ(Get(b, "alices", &s, kBob), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(Create(b, "alices", kBob).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  ASSERT_EQ(Get(b, "alices", &s, kAlice), grpc::StatusCode::OK);
  EXPECT_EQ(s.frames_processed(), 5);
  EXPECT_EQ(StreamFrames(*b.stub, "alices", 5, 8, kAlice).size(), 3u);
  std::filesystem::remove(tokens);
}

TEST_F(RedisSnapshotTest, DamagedForeignAndOversizedValuesAreRefused) {
  Replica a = Start(Options());
  ASSERT_TRUE(a.server);
  ASSERT_TRUE(Create(a, "good").ok());
  ASSERT_EQ(StreamFrames(*a.stub, "good", 0, 3).size(), 3u);
  a.server->Shutdown(milliseconds(1000));
  const std::optional<std::string> good = Value("good");
  ASSERT_TRUE(good.has_value());
  ASSERT_EQ(redis_.Command({"SET", kPrefix + std::string("garbage"),
                            "not a snapshot at all"}),
            "OK");
  std::string flipped = *good;
  flipped[flipped.size() / 2] ^= 0x40;
  ASSERT_EQ(redis_.Command({"SET", kPrefix + std::string("flipped"), flipped}),
            "OK");
  // Sound bytes under another session's key: they must not become it (nor
  // take its owner).
  ASSERT_EQ(redis_.Command({"SET", kPrefix + std::string("foreign"), *good}),
            "OK");
  ASSERT_EQ(redis_.Command({"SET", kPrefix + std::string("huge"),
                            std::string(2 * good->size(), 'x')}),
            "OK");

  // A server of its own (not a fleet's) restores the whole store at start.
  TrackerServer::Options o = Options();
  o.sessions.restore_on_start = true;
  o.sessions.max_snapshot_bytes = good->size() + good->size() / 2;
  Replica b = Start(o);
  ASSERT_TRUE(b.server);
  v1::Session s;
  ASSERT_EQ(Get(b, "good", &s), grpc::StatusCode::OK);
  EXPECT_EQ(s.frames_processed(), 3);
  for (const char* id : {"garbage", "flipped", "foreign", "huge"}) {
    EXPECT_EQ(Get(b, id, &s), grpc::StatusCode::NOT_FOUND) << id;
    EXPECT_FALSE(Value(id).has_value()) << id;
    EXPECT_EQ(redis_.Command({"EXISTS", kPrefix + std::string(id) + ":refused"}),
              "1")
        << id;
  }
  EXPECT_EQ(MetricValue(b.Metrics(), "posestream_snapshots_refused_total"), 4);
  EXPECT_EQ(MetricValue(b.Metrics(), "posestream_snapshots_restored_total"), 1);
}

TEST_F(RedisSnapshotTest, RedisGoingAwayCostsNoFrameAndItsComebackIsUsed) {
  const std::vector<core::FrameResult> expected = UninterruptedResults(50);
  TrackerServer::Options o = Options(/*every_frames=*/10);
  Replica a = Start(o);
  ASSERT_TRUE(a.server);
  ASSERT_TRUE(Create(a, "steady").ok());
  std::vector<v1::PoseEstimate> answers = StreamFrames(*a.stub, "steady", 0, 15);
  ASSERT_EQ(a.server->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_EQ(StoredLastFrame("steady"), 9);

  redis_.Kill();  // mid-session: every key gone with it
  for (const v1::PoseEstimate& e : StreamFrames(*a.stub, "steady", 15, 35))
    answers.push_back(e);
  ASSERT_EQ(answers.size(), 35u);  // every frame answered, and rightly
  for (int f = 0; f < 35; ++f) ExpectSame(answers[f], expected[f]);
  EXPECT_GE(MetricValue(a.Metrics(),
                        "posestream_snapshot_store_errors_total{op=\"write\"}"),
            1);
  // The newest snapshot waits for the store (frame 29's; 19's was replaced).
  EXPECT_EQ(a.server->sessions().FlushSnapshots(milliseconds(100)), 1);

  ASSERT_TRUE(redis_.Start());  // back, empty, on the same port
  ASSERT_EQ(a.server->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_EQ(StoredLastFrame("steady"), 29);
  for (const v1::PoseEstimate& e : StreamFrames(*a.stub, "steady", 35, 45))
    answers.push_back(e);
  ASSERT_EQ(a.server->sessions().FlushSnapshots(TestDeadline(10)), 0);
  EXPECT_EQ(StoredLastFrame("steady"), 39);  // reconnected for good

  // And the hand-over works again.
  a.server->Shutdown(milliseconds(1000));
  Replica b = Start(o);
  ASSERT_TRUE(b.server);
  for (const v1::PoseEstimate& e : StreamFrames(*b.stub, "steady", 45, 50))
    answers.push_back(e);
  ASSERT_EQ(answers.size(), 50u);
  for (int f = 35; f < 50; ++f) ExpectSame(answers[f], expected[f]);
}

TEST(RedisUrlTest, ParsesHostPortAndDatabase) {
  absl::StatusOr<RedisAddress> a = ParseRedisUrl("redis://cache.local:6380/2");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "cache.local");
  EXPECT_EQ(a->port, 6380);
  EXPECT_EQ(a->db, 2);
  a = ParseRedisUrl("redis://[::1]");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(a->port, 6379);
  EXPECT_EQ(a->db, 0);
  for (const char* bad :
       {"", "redis://", "http://h:1/0", "redis://h:0", "redis://h:70000",
        "redis://h:1/x", "redis://:pw@h:1/0", "redis://[::1"}) {
    EXPECT_FALSE(ParseRedisUrl(bad).ok()) << bad;
  }
}

}  // namespace
}  // namespace posestream::server
