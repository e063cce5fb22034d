#include "server/pose_tracker_service.h"

#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "proto/proto_conversion.h"
#include "server/log.h"
#include "server/process_memory.h"
#include "server/session_snapshot.h"
#include "server/status_mapping.h"

namespace posestream::server {
namespace {

grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* ctx,
                                      const grpc::Status& status) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    default:
      return "OTHER";
  }
}

std::string SessionIdOf(const grpc::CallbackServerContext* ctx) {
  const auto& md = ctx->client_metadata();
  const auto it = md.find("x-session-id");
  return it == md.end() ? std::string()
                        : std::string(it->second.data(), it->second.size());
}

}  // namespace

// One Track stream. States: reading (waiting for the client's next frame),
// working (a worker is tracking it), writing (its answer is on the wire): one
// at a time. Finish is always called outside mu_, once (guarded by finished_),
// because OnDone deletes the reactor.
class TrackReactor final
    : public grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate> {
 public:
  TrackReactor(PoseTrackerService* service, std::shared_ptr<SessionEntry> entry)
      : service_(service), entry_(std::move(entry)) {
    service_->Register(this);
    StartRead(&frame_);
  }

  // For draining: claims the finish of a stream that waits for the client, so
  // that the caller can Finish it; a stream with a frame in flight answers it
  // first and then finishes by itself (OnWriteDone sees the drain).
  bool ClaimForDrain() {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_ || state_ != State::kReading) return false;
    finished_ = true;
    return true;
  }

  void OnReadDone(bool ok) override {
    std::optional<grpc::Status> finish;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (finished_) return;
      if (!ok) {  // the client half-closed or went away
        finished_ = true;
        finish = service_->draining() ? Unavailable() : grpc::Status::OK;
      } else {
        state_ = State::kWorking;
      }
    }
    if (finish) {
      Finish(*finish);
    } else {
      service_->workers_->Submit([this] { Work(); });
    }
  }

  void OnWriteDone(bool ok) override {
    std::optional<grpc::Status> finish;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (finished_) return;
      if (!ok || service_->draining()) {
        finished_ = true;
        finish = ok ? Unavailable()
                    : grpc::Status(grpc::StatusCode::CANCELLED,
                                   "the client stopped reading");
      } else {
        state_ = State::kReading;
      }
    }
    if (finish) {
      Finish(*finish);
    } else {
      StartRead(&frame_);
    }
  }

  void OnDone() override {
    LogLine(absl::StrCat("stream on session ", entry_->id,
                         " ended after frame ", frame_.frame_index()));
    service_->sessions_->ReleaseStream(entry_);
    service_->Unregister(this);
    delete this;
  }

  static grpc::Status Unavailable() {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        "server is shutting down");
  }

 private:
  enum class State { kReading, kWorking, kWriting };

  void Work() {
    {
      std::lock_guard<std::mutex> session_lock(entry_->mu);
      if (IsRetry()) {
        answer_.ParseFromString(entry_->last_answer);
      } else {
        Track();
      }
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      state_ = State::kWriting;
    }
    StartWrite(&answer_);
  }

  // The client sent the last tracked frame again, the same bytes (its answer
  // was lost in a restart or a hand-over): it gets the same answer, and the
  // filter does not step twice.
  bool IsRetry() const {
    return !entry_->last_answer.empty() &&
           frame_.frame_index() == entry_->tracker->last_frame_index() &&
           Crc32(frame_.jpeg()) == entry_->last_frame_crc;
  }

  // Tracks frame_ into answer_; the caller holds the session's lock.
  void Track() {
    {
      // A session may use the workers that no other frame is using now.
      const int busy = ++service_->frames_in_work_;
      entry_->tracker->SetActiveThreads(
          std::max(1, service_->workers_->size() / busy));
      absl::StatusOr<core::FrameResult> result =
          entry_->tracker->ProcessJpeg(frame_.frame_index(), frame_.jpeg());
      --service_->frames_in_work_;
      entry_->last_used = std::chrono::steady_clock::now();
      if (result.ok()) {
        wire::FillEstimate(*result, &answer_);
        answer_.SerializeToString(&entry_->last_answer);
        entry_->last_frame_crc = Crc32(frame_.jpeg());
        service_->metrics_->RecordFrame(*result);
        service_->sessions_->AfterFrame(*entry_);
      } else {
        answer_.Clear();
        answer_.set_frame_index(frame_.frame_index());
        const grpc::Status s = ToGrpcStatus(result.status());
        answer_.mutable_error()->set_code(static_cast<int>(s.error_code()));
        answer_.mutable_error()->set_message(s.error_message());
        service_->metrics_->RecordFrameError(CodeName(s.error_code()));
      }
    }
  }

  PoseTrackerService* service_;
  std::shared_ptr<SessionEntry> entry_;
  std::mutex mu_;
  State state_ = State::kReading;
  bool finished_ = false;
  v1::Frame frame_;
  v1::PoseEstimate answer_;
};

// A stream that ends at once with a status.
class RefusedStream final
    : public grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate> {
 public:
  explicit RefusedStream(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

PoseTrackerService::PoseTrackerService(SessionManager* sessions,
                                       WorkerPool* workers,
                                       ServerMetrics* metrics,
                                       const TokenAuthenticator* authenticator)
    : sessions_(sessions),
      workers_(workers),
      metrics_(metrics),
      authenticator_(authenticator) {}

absl::StatusOr<std::string> PoseTrackerService::Identify(
    const grpc::CallbackServerContext* ctx) const {
  if (authenticator_ == nullptr) return std::string();
  const auto& md = ctx->client_metadata();
  const auto it = md.find("authorization");
  std::string value;
  if (it != md.end()) value.assign(it->second.data(), it->second.size());
  absl::StatusOr<std::string> who =
      authenticator_->Identify(it == md.end() ? nullptr : &value);
  if (!who.ok()) {
    metrics_->RecordUnauthenticated();
    LogLine(absl::StrCat("refused a call from ", ctx->peer(),
                         ": no valid bearer token"));
  }
  return who;
}

PoseTrackerService::~PoseTrackerService() = default;

grpc::ServerUnaryReactor* PoseTrackerService::CreateSession(
    grpc::CallbackServerContext* ctx, const v1::CreateSessionRequest* request,
    v1::Session* response) {
  if (draining_)
    return FinishUnary(ctx, grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                         "server is shutting down"));
  const absl::StatusOr<std::string> who = Identify(ctx);
  if (!who.ok()) return FinishUnary(ctx, ToGrpcStatus(who.status()));
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      sessions_->Create(*request, *who);
  if (!entry.ok()) {
    LogLine(absl::StrCat("CreateSession refused: ", entry.status().ToString()));
    return FinishUnary(ctx, ToGrpcStatus(entry.status()));
  }
  DescribeSession(**entry, response);
  ReleaseFreedMemory();  // what learning the background needed for a moment
  LogLine(absl::StrCat("session ", response->session_id(), " ready (",
                       core::AlgorithmName((*entry)->algorithm), ", model ",
                       request->motion_model(), ")"));
  metrics_->SetActiveSessions(sessions_->active_sessions());
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate>* PoseTrackerService::Track(
    grpc::CallbackServerContext* ctx) {
  if (draining_)
    return new RefusedStream(
        grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down"));
  const absl::StatusOr<std::string> who = Identify(ctx);
  if (!who.ok()) return new RefusedStream(ToGrpcStatus(who.status()));
  const std::string id = SessionIdOf(ctx);
  if (id.empty()) {
    return new RefusedStream(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                          "metadata x-session-id is required"));
  }
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      sessions_->AcquireStream(id, *who);
  if (!entry.ok()) return new RefusedStream(ToGrpcStatus(entry.status()));
  LogLine(absl::StrCat("stream opened on session ", id));
  return new TrackReactor(this, std::move(*entry));
}

grpc::ServerUnaryReactor* PoseTrackerService::GetSession(
    grpc::CallbackServerContext* ctx, const v1::GetSessionRequest* request,
    v1::Session* response) {
  const absl::StatusOr<std::string> who = Identify(ctx);
  if (!who.ok()) return FinishUnary(ctx, ToGrpcStatus(who.status()));
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      sessions_->Get(request->session_id(), *who);
  if (!entry.ok()) return FinishUnary(ctx, ToGrpcStatus(entry.status()));
  DescribeSession(**entry, response);
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerUnaryReactor* PoseTrackerService::CloseSession(
    grpc::CallbackServerContext* ctx, const v1::CloseSessionRequest* request,
    v1::Session* response) {
  const absl::StatusOr<std::string> who = Identify(ctx);
  if (!who.ok()) return FinishUnary(ctx, ToGrpcStatus(who.status()));
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      sessions_->Close(request->session_id(), *who);
  if (!entry.ok()) return FinishUnary(ctx, ToGrpcStatus(entry.status()));
  DescribeSession(**entry, response);
  entry->reset();  // the last reference unless a stream still ends
  ReleaseFreedMemory();
  metrics_->SetActiveSessions(sessions_->active_sessions());
  LogLine(absl::StrCat("session ", response->session_id(), " closed after ",
                       response->frames_processed(), " frames (",
                       response->frames_failed(), " refused)"));
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerUnaryReactor* PoseTrackerService::ListMotionModels(
    grpc::CallbackServerContext* ctx, const v1::ListMotionModelsRequest*,
    v1::ListMotionModelsResponse* response) {
  const absl::StatusOr<std::string> who = Identify(ctx);
  if (!who.ok()) return FinishUnary(ctx, ToGrpcStatus(who.status()));
  for (const std::string& name : sessions_->ModelNames())
    response->add_names(name);
  return FinishUnary(ctx, grpc::Status::OK);
}

void PoseTrackerService::BeginDrain() {
  draining_ = true;
  std::vector<TrackReactor*> waiting;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (TrackReactor* r : streams_) {
      if (r->ClaimForDrain()) waiting.push_back(r);
    }
  }
  // Claimed reactors cannot reach OnDone before their Finish, so they are alive
  // here.
  for (TrackReactor* r : waiting) r->Finish(TrackReactor::Unavailable());
}

int PoseTrackerService::open_streams() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(streams_.size());
}

void PoseTrackerService::Register(TrackReactor* r) {
  std::lock_guard<std::mutex> lock(mu_);
  streams_.insert(r);
  metrics_->SetOpenStreams(static_cast<int>(streams_.size()));
}

void PoseTrackerService::Unregister(TrackReactor* r) {
  std::lock_guard<std::mutex> lock(mu_);
  streams_.erase(r);
  metrics_->SetOpenStreams(static_cast<int>(streams_.size()));
}

}  // namespace posestream::server
