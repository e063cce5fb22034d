// The service's messages from a hostile client, against an in-process server
// with small limits, over a loopback TCP channel to it: CreateSession, Track,
// GetSession and CloseSession. Not over the server's in-process channel: with
// gRPC 1.51's in-process transport, every Track stream the server ends before
// the client half-closes (a refused session, ABORTED, CANCELLED, ...) keeps
// both its server and its client call (arenas, the client's completion queue)
// until the channel's transport closes, which here is never: about 20 KB a
// stream, 2.9 KB an input on the corpus, the fuzzing process's growth.
// Debian has no libprotobuf-mutator, so the messages are made
// structure-aware another way: the fuzzer's bytes are
// protobuf wire data merged over a valid message (a request that creates a
// session, a frame that is tracked), so a mutation replaces or adds fields of
// something that already gets far, instead of being a message of random fields.
// Input: up to kMaxCalls records [call][length: 2 bytes][payload]; call % 4:
//   0 CreateSession: the payload merged over a valid request for session
//     "f" + (call / 4) % 4;
//   1 Track on that session: the payload is frames [length: 1 byte][bytes],
//     each merged over the next valid frame; all written, then all read;
//   2 GetSession, 3 CloseSession: the payload is the session id (in the
//     request; the metadata names "f0").
// Every session created is closed after each input. What must hold, besides not
// crashing: a Track that ends OK answered every frame, in order; the server
// never ends a call with INTERNAL or UNKNOWN.
#include <google/protobuf/stubs/logging.h>
#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/concurrency/library_threads.h"
#include "core/synth/synth.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"
#include "posestream/v1/tracker.grpc.pb.h"
#include "proto/proto_conversion.h"
#include "server/log.h"
#include "server/tracker_server.h"
#include "tests/fuzz/fuzz_stats.h"

namespace {

using namespace posestream;

constexpr int kMaxCalls = 6;
constexpr int kSessions = 4;

struct Service {
  std::unique_ptr<server::TrackerServer> server;
  std::unique_ptr<v1::PoseTracker::Stub> stub;
  v1::CreateSessionRequest request;  // valid: creates a session
  std::string frame_jpeg;            // valid: is tracked
};

std::string Jpeg(const cv::Mat& image, int quality) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return std::string(buf.begin(), buf.end());
}

Service& TheService() {
  static Service* s = [] {
    auto* s = new Service;
    // As server_main does: OpenCV on the calling threads, not TBB's pool.
    core::RunLibrariesOnCallerThreads();
    // A few lines per call, millions of calls: the server's log and
    // protobuf's complaints about strings that are not UTF-8 go.
    server::EnableLogLines(false);
    google::protobuf::SetLogHandler(nullptr);
    // The camera at a quarter of 640x480 (160x120), as in
    // fuzz_tracked_frames: creation learns the background and every frame
    // is decoded and tracked at 1/16 of the pixels.
    const core::Calibration cal =
        core::Camera::Create(*core::SynthCalibration("C1", 1))
            ->Scaled(0.25)
            .calibration();
    const core::SynthBody body = core::SynthBody::ForHeight(1750);
    core::WalkOptions w;
    w.frames = 120;
    const std::vector<core::WalkFrame> walk = *core::GenerateWalk(w, body);
    core::PoseSequence seq;
    for (std::size_t f = 0; f < walk.size(); ++f) seq.Append(f, walk[f].joints);
    const core::SceneRenderer renderer(*core::Camera::Create(cal), 7);
    core::SynthRng rng(3);
    s->frame_jpeg =
        Jpeg(renderer.RenderPerson(walk[1], body,
                                   core::SynthAppearance::FromSeed(1), rng),
             50);
    server::TrackerServer::Options o;
    o.address = "127.0.0.1:0";
    o.workers = 1;
    o.max_message_bytes = 256 << 10;
    o.max_pending_creates = 2;
    o.sessions.max_sessions = kSessions;
    o.sessions.max_background_frames = 2;
    o.sessions.max_particles = 40;
    o.sessions.answers_kept = 4;
    o.sessions.max_smoothing_lag = 3;  // lagged sessions hold their answers
    o.sessions.jpeg.max_bytes = 128 << 10;
    o.sessions.jpeg.max_width = o.sessions.jpeg.max_height = 1024;
    s->server = std::move(*server::TrackerServer::Start(
        o, {{"walking", *core::TrainMotionModel({seq})}}));
    s->stub = v1::PoseTracker::NewStub(
        grpc::CreateChannel(absl::StrCat("127.0.0.1:", s->server->port()),
                            grpc::InsecureChannelCredentials()));
    v1::CreateSessionRequest& r = s->request;
    *r.mutable_camera() = wire::ToProto(cal);
    r.set_motion_model("walking");
    r.mutable_tracker()->set_num_particles(8);
    r.add_background_jpeg(Jpeg(renderer.RenderEmpty(rng), 50));
    for (int j = 0; j < core::kNumJoints; ++j) {
      v1::Point3* p = r.mutable_initial_pose()->add_joints();
      p->set_x(walk[0].joints(0, j));
      p->set_y(walk[0].joints(1, j));
      p->set_z(walk[0].joints(2, j));
    }
    return s;
  }();
  return *s;
}

// With POSESTREAM_FUZZ_STATS set, how far the calls got, printed at exit.
struct Stats {
  long calls = 0, created = 0, streams = 0, streams_ok = 0, answers = 0,
       tracked = 0, lost = 0;
};
void PrintStats(const Stats& t) {
  std::fprintf(stderr,
               "fuzz_service_messages stats: %ld calls, %ld sessions "
               "created, %ld Track streams (%ld OK), %ld answers, %ld "
               "tracked, %ld LOST\n",
               t.calls, t.created, t.streams, t.streams_ok, t.answers,
               t.tracked, t.lost);
}
Stats& TheStats() { return posestream::fuzz::FuzzStats<Stats, PrintStats>(); }

void Check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_service_messages: %s\n", what);
  std::abort();
}

// The server's own INTERNAL (status_mapping's "internal error") is a bug; gRPC
// itself answers INTERNAL to a request it cannot parse (a proto3 string that
// is not UTF-8, say), which is not.
void CheckStatus(const grpc::Status& st) {
  Check(!(st.error_code() == grpc::StatusCode::INTERNAL &&
          st.error_message() == "internal error"),
        "the server ended a call with its own INTERNAL");
  Check(st.error_code() != grpc::StatusCode::UNKNOWN, "a call ended UNKNOWN");
}

std::unique_ptr<grpc::ClientContext> Context(const std::string& session) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->AddMetadata("x-session-id", session);
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::seconds(20));
  return ctx;
}

// Returns the id of the session created, or "".
std::string Create(Service& s, const std::string& session,
                   std::string_view payload) {
  v1::CreateSessionRequest r = s.request;
  r.set_session_id(session);
  (void)r.MergeFromString(std::string(payload));  // what merged is sent
  auto ctx = Context(session);  // the metadata must stay a legal header value
  v1::Session out;
  const grpc::Status st = s.stub->CreateSession(ctx.get(), r, &out);
  CheckStatus(st);
  TheStats().created += st.ok();
  return st.ok() ? out.session_id() : "";
}

void Track(Service& s, const std::string& session, std::string_view payload) {
  std::vector<v1::Frame> frames;
  for (std::size_t at = 0; at < payload.size();) {
    const std::size_t n = std::min<std::size_t>(
        static_cast<uint8_t>(payload[at]), payload.size() - at - 1);
    v1::Frame f;
    f.set_frame_index(1000 + static_cast<int64_t>(frames.size()));
    f.set_jpeg(s.frame_jpeg);
    (void)f.MergeFromString(std::string(payload.substr(at + 1, n)));
    frames.push_back(std::move(f));
    at += 1 + n;
  }
  auto ctx = Context(session);
  auto rw = s.stub->Track(ctx.get());
  // Answers are read while frames are written, as a client must: the
  // transport buffers little (the in-process one nothing), so a client that
  // reads only after writing everything can stall the stream until its
  // deadline (20 s an input) once the server holds an answer it cannot hand
  // over.
  std::vector<v1::PoseEstimate> answers;
  std::thread reader([&] {
    for (v1::PoseEstimate e; rw->Read(&e);) answers.push_back(e);
  });
  std::size_t written = 0;
  while (written < frames.size() && rw->Write(frames[written])) ++written;
  frames.resize(written);
  rw->WritesDone();
  reader.join();
  const grpc::Status st = rw->Finish();
  CheckStatus(st);
  Stats& stats = TheStats();
  ++stats.streams;
  for (const v1::PoseEstimate& e : answers) {
    ++stats.answers;
    stats.tracked += !e.has_error();
    stats.lost += e.track_state() == v1::LOST;
  }
  if (!st.ok()) return;
  ++stats.streams_ok;
  Check(answers.size() == frames.size(), "an OK stream left frames unanswered");
  for (std::size_t i = 0; i < answers.size(); ++i)
    Check(answers[i].frame_index() == frames[i].frame_index(),
          "answers out of order");
}

void Get(Service& s, const std::string& id) {
  auto ctx = Context("f0");
  v1::GetSessionRequest r;
  r.set_session_id(id);
  v1::Session out;
  CheckStatus(s.stub->GetSession(ctx.get(), r, &out));
}

void Close(Service& s, const std::string& id) {
  auto ctx = Context("f0");
  v1::CloseSessionRequest r;
  r.set_session_id(id);
  v1::Session out;
  CheckStatus(s.stub->CloseSession(ctx.get(), r, &out));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  Service& s = TheService();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> created;
  std::size_t at = 0;
  for (int k = 0; k < kMaxCalls && at + 3 <= in.size(); ++k) {
    const uint8_t call = data[at];
    const std::size_t n = std::min<std::size_t>(
        data[at + 1] | (data[at + 2] << 8), in.size() - at - 3);
    const std::string_view payload = in.substr(at + 3, n);
    at += 3 + n;
    const std::string session = absl::StrCat("f", (call / 4) % kSessions);
    ++TheStats().calls;
    switch (call % 4) {
      case 0:
        created.push_back(Create(s, session, payload));
        break;
      case 1:
        Track(s, session, payload);
        break;
      case 2:
        Get(s, std::string(payload));
        break;
      default:
        Close(s, std::string(payload));
    }
  }
  // The next input starts from a server without sessions, whatever ids this
  // one's requests chose.
  for (const std::string& id : created)
    if (!id.empty()) Close(s, id);
  return 0;
}
