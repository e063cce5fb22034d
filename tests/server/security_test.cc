// TLS, mutual TLS and bearer tokens on a real channel, and sessions owned by
// the identity that created them.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/connection.h"
#include "client/health_check.h"
#include "core/support/text_file.h"
#include "server/pose_tracker_service.h"
#include "server/token_authenticator.h"
#include "server/tracker_server.h"
#include "tests/server/service_test_data.h"

namespace posestream::server {
namespace {

namespace fs = std::filesystem;

TEST(TokenAuthenticatorTest, ParsesIdentitiesAndTokens) {
  absl::StatusOr<TokenAuthenticator> a = TokenAuthenticator::Parse(
      "# operators\nalice  0123456789abcdef0123\n\n bob\tfedcba9876543210ffff "
      "\n",
      "tokens");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->size(), 2);
  const std::string alice = "Bearer 0123456789abcdef0123";
  const std::string bob = "Bearer fedcba9876543210ffff";
  EXPECT_EQ(*a->Identify(&alice), "alice");
  EXPECT_EQ(*a->Identify(&bob), "bob");
  for (const std::string bad :
       {"", "Bearer", "Bearer ", "bearer 0123456789abcdef0123",
        "Basic 0123456789abcdef0123", "Bearer 0123456789abcdef012",
        "Bearer 0123456789abcdef01234", "Bearer  0123456789abcdef0123"}) {
    EXPECT_EQ(a->Identify(&bad).status().code(),
              absl::StatusCode::kUnauthenticated)
        << "'" << bad << "'";
  }
  EXPECT_EQ(a->Identify(nullptr).status().code(),
            absl::StatusCode::kUnauthenticated);
}

TEST(TokenAuthenticatorTest, RefusesMalformedFilesNamingTheLine) {
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {"alice\n", "tokens:1: expected IDENTITY TOKEN"},
      {"alice a b c\n", "tokens:1: expected IDENTITY TOKEN"},
      {"# c\nalice short\n", "tokens:2: token must be 16..512"},
      {"alice 0123456789abcdef\nalice fedcba9876543210\n",
       "tokens:2: identity 'alice' appears twice"},
      {"alice 0123456789abcdef\nbob 0123456789abcdef\n",
       "tokens:2: a token appears twice"},
      {"# nothing\n\n", "tokens: no tokens"},
  };
  for (const auto& c : cases) {
    const absl::Status s = TokenAuthenticator::Parse(c.text, "tokens").status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.text;
    EXPECT_NE(s.message().find(c.message), std::string::npos)
        << s.message() << " / " << c.message;
  }
  EXPECT_FALSE(TokenAuthenticator::FromFile("/nonexistent/tokens").ok());
}

// A CA, a server certificate for localhost and 127.0.0.1 and a client
// certificate, made with the openssl command line once per test run.
class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("posestream_security_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "san.ext")
        << "subjectAltName=DNS:localhost,IP:127.0.0.1\n";
    const std::string d = dir_->string();
    const std::string key =
        "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
    const std::string script =
        "cd " + d + " && openssl req -x509 " + key +
        " -keyout ca.key -out ca.pem -days 2 -subj /CN=posestream-test-ca && "
        "openssl req " +
        key +
        " -keyout server.key -out server.csr -subj /CN=localhost && "
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key "
        "-CAcreateserial -out server.pem -days 2 -extfile san.ext && "
        "openssl req " +
        key +
        " -keyout client.key -out client.csr -subj /CN=client && "
        "openssl x509 -req -in client.csr -CA ca.pem -CAkey ca.key "
        "-CAcreateserial -out client.pem -days 2 && "
        "printf 'alice 0123456789abcdef0123\\nbob fedcba9876543210ffff\\n' > "
        "tokens && echo 0123456789abcdef0123 > alice.token && "
        "echo fedcba9876543210ffff > bob.token && "
        "echo not-a-valid-token-at-all > wrong.token";
    ASSERT_EQ(
        std::system(("(" + script + ") >" + d + "/openssl.log 2>&1").c_str()),
        0)
        << "openssl failed; see " << d << "/openssl.log";
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string File(const std::string& name) {
    return (*dir_ / name).string();
  }

  void Start(TrackerServer::Options o) {
    o.address = "127.0.0.1:0";
    absl::StatusOr<std::unique_ptr<TrackerServer>> s =
        TrackerServer::Start(o, {{"walking", TestData().model}});
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = std::move(*s);
  }
  std::string Address() const {
    return "127.0.0.1:" + std::to_string(server_->port());
  }
  std::unique_ptr<client::Connection> Connect(client::ClientSecurity s) {
    return std::move(*client::Connection::Open(Address(), s));
  }
  static grpc::Status ListModels(client::Connection& c) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::seconds(5));
    c.Prepare(&ctx);
    v1::ListMotionModelsResponse r;
    return c.tracker()->ListMotionModels(&ctx, {}, &r);
  }
  // Creates session `id` (the generated test request) as c's identity.
  static grpc::Status Create(client::Connection& c, const std::string& id) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(30));
    c.Prepare(&ctx, id);
    v1::Session s;
    return c.tracker()->CreateSession(&ctx, Request(id), &s);
  }
  // Streams the test video's first `frames` frames on session `id` as c's
  // identity, one at a time, and expects every answer to be the offline
  // tracker's.
  static void ExpectTrackedAsOffline(client::Connection& c,
                                     const std::string& id, int frames) {
    auto offline = Offline();
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    c.Prepare(&ctx, id);
    auto rw = c.tracker()->Track(&ctx);
    for (int f = 0; f < frames; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg(TestData().frames[f]);
      ASSERT_TRUE(rw->Write(frame));
      v1::PoseEstimate e;
      ASSERT_TRUE(rw->Read(&e));
      ExpectSame(e, *offline->ProcessJpeg(f, TestData().frames[f]));
    }
    rw->WritesDone();
    EXPECT_TRUE(rw->Finish().ok());
  }
  static client::ClientSecurity Token(const std::string& name) {
    client::ClientSecurity s;
    s.auth_token_file = File(name);
    return s;
  }

  static fs::path* dir_;
  std::unique_ptr<TrackerServer> server_;
};
fs::path* SecurityTest::dir_ = nullptr;

TEST_F(SecurityTest, TokensAreRequiredAndSessionsBelongToTheirCreator) {
  TrackerServer::Options o;
  o.auth_token_file = File("tokens");
  Start(o);
  auto anonymous = Connect({});
  auto wrong = Connect(Token("wrong.token"));
  auto alice = Connect(Token("alice.token"));
  auto bob = Connect(Token("bob.token"));
  EXPECT_EQ(ListModels(*anonymous).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ListModels(*wrong).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(ListModels(*alice).ok());
  // Probes need no token.
  EXPECT_TRUE(*client::CheckServing(Address(), {}, std::chrono::seconds(5)));

  const v1::CreateSessionRequest request = Request("alices");
  {
    grpc::ClientContext ctx;
    anonymous->Prepare(&ctx, "alices");
    v1::Session s;
    EXPECT_EQ(
        anonymous->tracker()->CreateSession(&ctx, request, &s).error_code(),
        grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext ctx;
    alice->Prepare(&ctx, "alices");
    v1::Session s;
    const grpc::Status st = alice->tracker()->CreateSession(&ctx, request, &s);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  // Bob cannot see, stream to or close Alice's session, nor take its id.
  auto get = [&](client::Connection& c) {
    grpc::ClientContext ctx;
    c.Prepare(&ctx, "alices");
    v1::GetSessionRequest r;
    r.set_session_id("alices");
    v1::Session s;
    return c.tracker()->GetSession(&ctx, r, &s).error_code();
  };
  EXPECT_EQ(get(*bob), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(get(*alice), grpc::StatusCode::OK);
  {
    grpc::ClientContext ctx;
    bob->Prepare(&ctx, "alices");
    auto rw = bob->tracker()->Track(&ctx);
    v1::Frame f;
    f.set_frame_index(0);
    f.set_jpeg(TestData().frames[0]);
    rw->Write(f);
    rw->WritesDone();
    EXPECT_EQ(rw->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext ctx;
    bob->Prepare(&ctx, "alices");
    v1::CloseSessionRequest r;
    r.set_session_id("alices");
    v1::Session s;
    EXPECT_EQ(bob->tracker()->CloseSession(&ctx, r, &s).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext ctx;
    bob->Prepare(&ctx, "alices");
    v1::Session s;
    EXPECT_EQ(bob->tracker()->CreateSession(&ctx, request, &s).error_code(),
              grpc::StatusCode::ALREADY_EXISTS);
  }
  {  // Alice's stream works.
    grpc::ClientContext ctx;
    alice->Prepare(&ctx, "alices");
    auto rw = alice->tracker()->Track(&ctx);
    v1::Frame f;
    f.set_frame_index(0);
    f.set_jpeg(TestData().frames[0]);
    ASSERT_TRUE(rw->Write(f));
    v1::PoseEstimate e;
    ASSERT_TRUE(rw->Read(&e));
    EXPECT_FALSE(e.has_error()) << e.error().message();
    rw->WritesDone();
    EXPECT_TRUE(rw->Finish().ok());
  }
  EXPECT_NE(server_->metrics().Text().find(
                "posestream_unauthenticated_calls_total 3"),
            std::string::npos)
      << server_->metrics().Text();
}

// Per-identity limits (issue 21): Alice takes every session she may and
// floods frames on two streams; Bob still gets a session, and every one of
// his frames is answered as the offline tracker answers it, while hers beyond
// the quota are refused without being decoded.
TEST_F(SecurityTest, OneIdentityCannotStarveAnother) {
  TrackerServer::Options o;
  o.auth_token_file = File("tokens");
  o.sessions.max_sessions = 4;
  o.sessions.max_sessions_per_identity = 2;
  o.frame_quota.per_second = 2;
  o.frame_quota.burst = 10;
  // Refusals answered at once: this test counts them (the pause has its own,
  // AnIdentityOverItsFrameQuotaIsSlowedDown).
  o.quota_pause = std::chrono::milliseconds(0);
  Start(o);
  auto alice = Connect(Token("alice.token"));
  auto bob = Connect(Token("bob.token"));
  ASSERT_TRUE(Create(*alice, "alice-1").ok());
  ASSERT_TRUE(Create(*alice, "alice-2").ok());
  const grpc::Status third = Create(*alice, "alice-3");
  EXPECT_EQ(third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(third.error_message().find(
                "identity 'alice' holds its limit of 2 sessions"),
            std::string::npos)
      << third.error_message();
  // The server holds 2 of its 4: Bob is not locked out.
  const grpc::Status bobs = Create(*bob, "bob-1");
  ASSERT_TRUE(bobs.ok()) << bobs.error_message();

  // Alice sends frames as fast as they are answered, on both her sessions.
  // They are not JPEGs, so the ones admitted cost little too (an error each).
  constexpr int kFlood = 300;
  std::atomic<int> admitted{0}, over_quota{0}, other{0};
  const auto flood = [&](const std::string& id) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(60));
    alice->Prepare(&ctx, id);
    auto rw = alice->tracker()->Track(&ctx);
    for (int f = 0; f < kFlood; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg("not a JPEG");
      v1::PoseEstimate e;
      if (!rw->Write(frame) || !rw->Read(&e)) break;
      const int code = e.error().code();
      (code == grpc::StatusCode::RESOURCE_EXHAUSTED ? over_quota
       : code == grpc::StatusCode::INVALID_ARGUMENT ? admitted
                                                    : other)++;
    }
    rw->WritesDone();
    EXPECT_TRUE(rw->Finish().ok());
  };
  const auto start = std::chrono::steady_clock::now();
  std::thread flood1(flood, "alice-1"), flood2(flood, "alice-2");
  // Meanwhile Bob tracks 8 frames, within his own burst of 10.
  ExpectTrackedAsOffline(*bob, "bob-1", 8);
  flood1.join();
  flood2.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf("alice: %d frames admitted, %d over her quota in %.2f s\n",
              admitted.load(), over_quota.load(), seconds);
  EXPECT_EQ(admitted + over_quota + other, 2 * kFlood);
  EXPECT_EQ(other, 0);
  // Her burst and her rate over the whole run, over both streams.
  EXPECT_LE(admitted, 10 + 2 * seconds + 1) << seconds << " s";
  EXPECT_GT(over_quota, 0);
  const std::string metrics = server_->metrics().Text();
  EXPECT_NE(metrics.find("posestream_limit_refusals_total{limit=\""
                         "max_sessions_per_identity\"} 1"),
            std::string::npos)
      << metrics;
  EXPECT_NE(metrics.find(absl::StrCat("posestream_limit_refusals_total{limit=\""
                                      "max_frames_per_second_per_identity\"} ",
                                      over_quota.load())),
            std::string::npos)
      << metrics;
}

// The creation quota (issue 21's soak: two churners kept the creation thread
// busy): Alice creates and closes sessions on 8 threads as fast as she can,
// enough to keep all 4 places for pending creations full without the quota.
// With it, her excess is refused before it queues, so each of Bob's creations
// finds a place and succeeds, and hers stay within her burst and rate.
TEST_F(SecurityTest, OneIdentityCannotStarveAnothersCreations) {
  TrackerServer::Options o;
  o.auth_token_file = File("tokens");
  o.max_pending_creates = 4;
  o.create_quota.per_second = 1;
  o.create_quota.burst = 3;
  Start(o);
  std::atomic<bool> stop{false};
  std::atomic<int> created{0}, over_quota{0}, other{0};
  const auto churn = [&](int k) {
    auto alice = Connect(Token("alice.token"));
    for (int n = 0; !stop; ++n) {
      const std::string id = absl::StrCat("alice-", k, "-", n);
      const grpc::Status st = Create(*alice, id);
      if (st.ok()) {
        ++created;
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + TestDeadline(10));
        alice->Prepare(&ctx, id);
        v1::CloseSessionRequest close;
        close.set_session_id(id);
        v1::Session s;
        EXPECT_TRUE(alice->tracker()->CloseSession(&ctx, close, &s).ok());
      } else if (st.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
                 st.error_message().find("session creations/s") !=
                     std::string::npos) {
        ++over_quota;
      } else {
        ++other;
      }
    }
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> churners;
  for (int k = 0; k < 8; ++k) churners.emplace_back(churn, k);
  // Bob starts once Alice's burst has been created (until then it holds 3
  // places) and she is being refused.
  const auto wait_until = std::chrono::steady_clock::now() + TestDeadline(30);
  while ((created < 3 || over_quota == 0) &&
         std::chrono::steady_clock::now() < wait_until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(created, 3);
  ASSERT_GT(over_quota, 0);
  auto bob = Connect(Token("bob.token"));
  for (int i = 0; i < 3; ++i) {
    const grpc::Status st = Create(*bob, absl::StrCat("bob-", i));
    EXPECT_TRUE(st.ok()) << i << ": " << st.error_message();
  }
  // Long enough for Alice's rate, not only her burst, to show.
  std::this_thread::sleep_until(
      std::max(start + std::chrono::milliseconds(2500),
               std::chrono::steady_clock::now()));
  stop = true;
  for (std::thread& t : churners) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf("alice: %d sessions created, %d over her quota in %.2f s\n",
              created.load(), over_quota.load(), seconds);
  EXPECT_EQ(other, 0);
  EXPECT_LE(created, 3 + 1 * seconds + 1) << seconds << " s";
  EXPECT_GE(created, 3);
  const std::string metrics = server_->metrics().Text();
  EXPECT_NE(metrics.find(absl::StrCat("posestream_limit_refusals_total{limit=\""
                                      "max_creates_per_second_per_identity\"} ",
                                      over_quota.load())),
            std::string::npos)
      << metrics;
  EXPECT_EQ(metrics.find("limit=\"max_pending_creates\""), std::string::npos)
      << metrics;
}

// An identity over its frame quota is slowed down, not only refused: after a
// refused frame its stream reads the next one only after a pause (one frame
// interval, doubling with each refusal in a row, up to quota_pause), so a
// client that writes as fast as it can gets far fewer frames read, and
// refused, than it sends; Bob, within his quota, is not held up.
TEST_F(SecurityTest, AnIdentityOverItsFrameQuotaIsSlowedDown) {
  constexpr auto kFor = std::chrono::seconds(2);
  const auto flood = [&](std::chrono::milliseconds pause) {
    TrackerServer::Options o;
    o.auth_token_file = File("tokens");
    o.frame_quota.per_second = 10;
    o.frame_quota.burst = 10;
    o.quota_pause = pause;
    Start(o);
    auto alice = Connect(Token("alice.token"));
    EXPECT_TRUE(Create(*alice, "alice-1").ok());
    grpc::ClientContext ctx;
    alice->Prepare(&ctx, "alice-1");
    auto rw = alice->tracker()->Track(&ctx);
    int refused = 0, answered = 0;
    std::thread reader([&] {
      for (v1::PoseEstimate e; rw->Read(&e); ++answered)
        refused += e.error().code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
    });
    // 500 frames/s: the stream window holds far more of these small frames
    // than that, so writing never blocks, whether the server reads or not.
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; std::chrono::steady_clock::now() < start + kFor; ++f) {
      v1::Frame frame;
      frame.set_frame_index(f);
      frame.set_jpeg("not a JPEG");  // admitted ones cost an error each
      if (!rw->Write(frame)) break;
      std::this_thread::sleep_until(start + f * std::chrono::milliseconds(2));
    }
    ctx.TryCancel();  // what was not read by now stays unread
    reader.join();
    EXPECT_EQ(rw->Finish().error_code(), grpc::StatusCode::CANCELLED);
    // Bob, within his burst, is answered as if Alice were not there.
    auto bob = Connect(Token("bob.token"));
    EXPECT_TRUE(Create(*bob, "bob-1").ok());
    ExpectTrackedAsOffline(*bob, "bob-1", 4);
    server_.reset();
    std::printf("quota_pause %lld ms: %d of alice's frames answered, %d "
                "refused in %lld s\n",
                static_cast<long long>(pause.count()), answered, refused,
                static_cast<long long>(kFor.count()));
    return refused;
  };
  const int at_once = flood(std::chrono::milliseconds(0));
  const int paused = flood(std::chrono::milliseconds(400));
  // Paused: after her burst of 10, each refusal waits one frame interval
  // (100 ms), by when a token has come, so about one refusal per frame
  // admitted: 20 in 2 s; leave room for a slow machine.
  EXPECT_LE(paused, 30);
  EXPECT_GT(paused, 0);
  EXPECT_GT(at_once, 5 * paused);
}

// A CreateSession refused by the quota is answered only after the pause
// (nothing earlier), at most kMaxPausedRefusals of an identity's at a time
// (the rest at once), and a draining server answers the paused ones at once.
TEST_F(SecurityTest, RefusedCreationsWaitOutThePause) {
  TrackerServer::Options o;
  o.auth_token_file = File("tokens");
  o.create_quota.per_second = 0.01;
  o.create_quota.burst = 1;
  o.quota_pause = std::chrono::seconds(2);
  Start(o);
  auto alice = Connect(Token("alice.token"));
  ASSERT_TRUE(Create(*alice, "alice-0").ok());
  constexpr int kCalls = PoseTrackerService::kMaxPausedRefusals + 2;
  std::vector<double> seconds(kCalls);
  std::vector<grpc::StatusCode> codes(kCalls);
  std::vector<std::thread> calls;
  for (int i = 0; i < kCalls; ++i) {
    calls.emplace_back([&, i] {
      const auto start = std::chrono::steady_clock::now();
      codes[i] = Create(*alice, absl::StrCat("alice-", i + 1)).error_code();
      seconds[i] = std::chrono::duration<double>(
                       std::chrono::steady_clock::now() - start)
                       .count();
    });
  }
  for (std::thread& t : calls) t.join();
  std::sort(seconds.begin(), seconds.end());
  for (int i = 0; i < kCalls; ++i)
    EXPECT_EQ(codes[i], grpc::StatusCode::RESOURCE_EXHAUSTED) << i;
  // Two had no place to wait; the others waited out the 2 s.
  EXPECT_LT(seconds[1], 2.0) << seconds[1];
  EXPECT_GE(seconds[2], 1.99) << seconds[2];

  // A paused refusal does not hold up a drain.
  o.quota_pause = std::chrono::seconds(60);
  Start(o);
  alice = Connect(Token("alice.token"));
  ASSERT_TRUE(Create(*alice, "alice-0").ok());
  const auto start = std::chrono::steady_clock::now();
  std::thread paused([&] {
    EXPECT_EQ(Create(*alice, "alice-1").error_code(),
              grpc::StatusCode::RESOURCE_EXHAUSTED);
  });
  // Shut down once the refusal waits (it is counted before its pause).
  while (server_->metrics().Text().find(
             "limit=\"max_creates_per_second_per_identity\"} 1") ==
             std::string::npos &&
         std::chrono::steady_clock::now() < start + TestDeadline(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  server_->Shutdown(std::chrono::seconds(5));
  paused.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

// Without tokens every caller is the one anonymous identity: the per-identity
// limits do not apply (there is no one to be fair between), only the server's.
TEST_F(SecurityTest, PerIdentityLimitsLeaveTheAnonymousIdentityAlone) {
  TrackerServer::Options o;
  o.sessions.max_sessions = 3;
  o.sessions.max_sessions_per_identity = 1;
  o.create_quota.per_second = 1;
  o.create_quota.burst = 1;
  Start(o);
  auto anonymous = Connect({});
  for (const std::string id : {"a", "b", "c"}) {
    grpc::ClientContext ctx;
    anonymous->Prepare(&ctx, id);
    v1::Session s;
    EXPECT_TRUE(anonymous->tracker()->CreateSession(&ctx, Request(id), &s).ok())
        << id;
  }
  TrackerServer::Options bad;
  bad.address = "127.0.0.1:0";
  bad.sessions.max_sessions_per_identity = 0;
  EXPECT_EQ(TrackerServer::Start(bad, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(SecurityTest, TlsServesOnlyClientsThatVerifyIt) {
  TrackerServer::Options o;
  o.tls_cert_file = File("server.pem");
  o.tls_key_file = File("server.key");
  Start(o);
  client::ClientSecurity verified;
  verified.tls_ca_file = File("ca.pem");
  EXPECT_TRUE(ListModels(*Connect(verified)).ok());
  EXPECT_TRUE(
      *client::CheckServing(Address(), verified, std::chrono::seconds(5)));
  EXPECT_FALSE(ListModels(*Connect({})).ok());  // plaintext to a TLS port
  client::ClientSecurity untrusted;  // the system's roots do not know our CA
  untrusted.tls_ca_file = File("client.pem");
  EXPECT_FALSE(ListModels(*Connect(untrusted)).ok());
}

TEST_F(SecurityTest, MutualTlsRequiresAClientCertificate) {
  TrackerServer::Options o;
  o.tls_cert_file = File("server.pem");
  o.tls_key_file = File("server.key");
  o.tls_client_ca_file = File("ca.pem");
  Start(o);
  client::ClientSecurity no_cert;
  no_cert.tls_ca_file = File("ca.pem");
  EXPECT_FALSE(ListModels(*Connect(no_cert)).ok());
  client::ClientSecurity with_cert = no_cert;
  with_cert.tls_cert_file = File("client.pem");
  with_cert.tls_key_file = File("client.key");
  EXPECT_TRUE(ListModels(*Connect(with_cert)).ok());
}

TEST_F(SecurityTest, BadSecurityOptionsAreRefusedAtStart) {
  TrackerServer::Options o;
  o.address = "127.0.0.1:0";
  o.tls_cert_file = File("server.pem");  // no key
  EXPECT_EQ(TrackerServer::Start(o, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  o.tls_key_file = File("missing.key");
  EXPECT_FALSE(TrackerServer::Start(o, {}).ok());
  TrackerServer::Options a;
  a.address = "127.0.0.1:0";
  a.auth_token_file = File("alice.token");  // one field per line
  const absl::Status s = TrackerServer::Start(a, {}).status();
  EXPECT_NE(s.message().find("expected IDENTITY TOKEN"), std::string::npos)
      << s;
  client::ClientSecurity half;
  half.tls_cert_file = File("client.pem");
  EXPECT_FALSE(client::Connection::Open("127.0.0.1:1", half).ok());
}

}  // namespace
}  // namespace posestream::server
