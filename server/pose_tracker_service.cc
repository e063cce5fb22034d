#include "server/pose_tracker_service.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/strings/str_cat.h"
#include "proto/proto_conversion.h"
#include "server/limit_refusal.h"
#include "server/log.h"
#include "server/process_memory.h"
#include "server/session_snapshot.h"
#include "server/status_mapping.h"
#include "server/stream_holder.h"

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

// One Track stream, as a small pipeline: one read is kept outstanding while
// up to kInbox frames wait, one frame is tracked at a time, and its answer
// goes out while the next is tracked. While a frame is tracked, the frame
// after it (when already received) is handed to the session as its look-ahead,
// so its decode and evidence overlap the filter step. The bounds keep a client
// that stops reading from costing more than a few frames and answers: reads
// stop when the inbox is full, and work stops while kOutbox answers wait.
// With a smoothing lag a tracked frame's answer comes only once the frames
// after it are tracked: every frame takes a slot in pending_, in the order
// read, and answers leave for the outbox from its head as their slots fill,
// so they stay one per frame and in order. When the client half-closes (or
// the stream is stopping), the frames still held are answered (Flush).
// Finish is always called outside mu_, once (guarded by finished_), because
// OnDone deletes the reactor; the session is let go of just before (End).
// Locks: a session's `mu` may be held while taking a reactor's mu_ (Supersede),
// never the other way round.
class TrackReactor final
    : public grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate>,
      public StreamHolder {
 public:
  // Takes session `id` for `owner` (over from a stream that still has it), or
  // ends at once with why not.
  TrackReactor(PoseTrackerService* service, const std::string& id,
               const std::string& owner)
      : service_(service), id_(id) {
    service_->Register(this);
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++acting_;  // nothing may finish the stream before it has started
    }
    absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
        service_->sessions_->AcquireStream(id, owner, this);
    if (entry.ok()) LogLine(absl::StrCat("stream opened on session ", id));
    Actions first;
    {
      std::lock_guard<std::mutex> lock(mu_);
      --acting_;  // Plan counts itself
      if (entry.ok()) {
        entry_ = std::move(*entry);
        lagged_ = entry_->tracker->smoothing_lag() > 0;
      } else {
        end_ = ToGrpcStatus(entry.status());
      }
      first = Plan();
    }
    Act(first);
  }

  // A newer stream of the owner has the session now (called under the
  // session's lock): track nothing more, end with ABORTED. A frame being
  // tracked finishes first; frames received and not started are left to the
  // new stream, whose client sends them again.
  std::function<void()> Supersede() override {
    service_->metrics_->RecordStreamSuperseded();
    LogLine(
        absl::StrCat("stream on session ", id_, " taken over by a newer one"));
    std::lock_guard<std::mutex> lock(mu_);
    if (!end_) {
      end_ = grpc::Status(grpc::StatusCode::ABORTED,
                          "another stream of this session took over");
    }
    const std::optional<grpc::Status> finish = FinishDue();
    if (!finish) return {};  // something in flight: it finishes by itself
    // Not End: the session is no longer this stream's to release.
    return [this, status = *finish] { Finish(status); };
  }

  // For draining, under the service's lock: kClaimed claims the finish of a
  // stream that has nothing of its own in flight (it waits for the client;
  // the caller then Ends it); kFlush marks one that is idle but holds
  // smoothed frames as acting, so that it stays alive until the caller's
  // FlushForDrain answers them. A stream tracking or writing answers what it
  // has and then finishes by itself (it sees the drain).
  enum class DrainStep { kNone, kClaimed, kFlush };
  DrainStep ForDrain() {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_ || acting_ > 0 || working_ || writing_ || read_paused_ ||
        !outbox_.empty())
      return DrainStep::kNone;
    if (FlushDue()) {
      ++acting_;
      return DrainStep::kFlush;
    }
    finished_ = true;
    return DrainStep::kClaimed;
  }
  void FlushForDrain() {
    Actions next;
    {
      std::lock_guard<std::mutex> lock(mu_);
      --acting_;  // ForDrain's
      next = Plan();
    }
    Act(next);
  }

  // Lets go of the session, then sends `status`: a client that opens its next
  // stream as soon as it has the status finds the session free. After
  // finished_ is set nothing tracks a frame of this stream again.
  void End(const grpc::Status& status) {
    if (entry_) service_->sessions_->ReleaseStream(entry_, this);
    Finish(status);
  }

  void OnReadDone(bool ok) override {
    Actions next;
    // The quota is charged when a frame is read, not when a worker gets to
    // it, so that the frames read ahead of a busy worker (up to kInbox) are
    // not charged as one burst when it catches up. Frames still held by the
    // transport behind them are charged when they are read.
    const Arrival arrival{std::chrono::steady_clock::now(),
                          ok && service_->AdmitFrame(entry_->owner)};
    {
      std::lock_guard<std::mutex> lock(mu_);
      reading_ = false;
      if (finished_) return;
      if (ok) {
        inbox_.push_back(std::move(incoming_));
        arrivals_.push_back(arrival);
        incoming_.Clear();
        refused_in_a_row_ = arrival.admitted ? 0 : refused_in_a_row_ + 1;
        PauseReading(service_->ReadPauseAfter(refused_in_a_row_));
      } else {
        client_done_ = true;  // the client half-closed or went away
      }
      next = Plan();
    }
    Act(next);
  }

  void OnWriteDone(bool ok) override {
    Actions next;
    {
      std::lock_guard<std::mutex> lock(mu_);
      writing_ = false;
      if (finished_) return;
      if (!ok) {
        end_ = grpc::Status(grpc::StatusCode::CANCELLED,
                            "the client stopped reading");
      }
      next = Plan();
    }
    Act(next);
  }

  void OnDone() override {
    if (entry_) {
      LogLine(absl::StrCat("stream on session ", entry_->id,
                           " ended after frame ", last_index_));
      // Only when no Finish of ours ran (a server shutdown cancels streams);
      // otherwise End has let go already, or the session was taken over.
      service_->sessions_->ReleaseStream(entry_, this);
    }
    service_->Unregister(this);
    delete this;
  }

  static grpc::Status Unavailable() {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        "server is shutting down");
  }

 private:
  static constexpr std::size_t kInbox = 2;   // frames received, not tracked
  static constexpr std::size_t kOutbox = 1;  // answers waiting for the wire

  // What Plan decided, done by Act outside mu_.
  struct Actions {
    bool read = false, work = false, write = false, flush = false;
  };

  // Under mu_: the held frames are still to be answered and no frame of
  // this stream will be tracked any more.
  bool FlushDue() const {
    const bool stopping = end_.has_value() || service_->draining();
    return lagged_ && !flushed_ &&
           ((client_done_ && inbox_.empty()) || stopping);
  }

  // Under mu_: `answers` into their frames' slots, then every answer at the
  // head of pending_ that is ready into the outbox.
  void Deliver(std::vector<v1::PoseEstimate> answers) {
    for (v1::PoseEstimate& a : answers) {
      for (Slot& slot : pending_) {
        if (!slot.ready && slot.frame_index == a.frame_index()) {
          slot.answer = std::move(a);
          slot.ready = true;
          break;
        }
      }
    }
    while (!pending_.empty() && pending_.front().ready) {
      last_index_ = pending_.front().frame_index;
      outbox_.push_back(std::move(pending_.front().answer));
      pending_.pop_front();
    }
  }

  // Under mu_: no read starts for `pause` (0: none). The stream cannot
  // finish meanwhile, so the reactor outlives the callback.
  void PauseReading(std::chrono::milliseconds pause) {
    if (pause.count() <= 0) return;
    read_paused_ = true;
    service_->delayed_.At(std::chrono::steady_clock::now() + pause, [this] {
      Actions next;
      {
        std::lock_guard<std::mutex> lock(mu_);
        read_paused_ = false;
        next = Plan();
      }
      Act(next);
    });
  }

  // Under mu_: starts whatever can go on now. The caller must then Act, which
  // also finishes the stream when that is due.
  Actions Plan() {
    Actions a;
    ++acting_;
    const bool stopping = end_.has_value() || service_->draining();
    if (!writing_ && !outbox_.empty() && !end_) {
      writing_ = true;
      on_wire_ = std::move(outbox_.front());
      outbox_.pop_front();
      a.write = true;
    }
    if (!working_ && !stopping && !inbox_.empty() && outbox_.size() < kOutbox) {
      working_ = true;
      a.work = true;
    } else if (!working_ && FlushDue()) {
      working_ = true;
      a.flush = true;
    }
    if (!reading_ && !read_paused_ && !client_done_ && !stopping &&
        inbox_.size() < kInbox) {
      reading_ = true;
      a.read = true;
    }
    return a;
  }

  // Under mu_: the status to finish with, when the stream is over and no
  // thread will touch the reactor again. A frame being tracked always gets to
  // its end first (OnDone deletes the reactor); a read or write still on the
  // wire does not matter, as OnDone waits for its reaction.
  std::optional<grpc::Status> FinishDue() {
    if (finished_ || acting_ > 0 || working_ || read_paused_)
      return std::nullopt;
    std::optional<grpc::Status> status;
    // Held frames are answered before a normal end (a failed stream leaves
    // them to ReleaseStream, which keeps them for the client's next stream).
    const bool answered =
        !writing_ && outbox_.empty() && pending_.empty() && !FlushDue();
    if (end_) {
      status = end_;
    } else if (answered && service_->draining()) {
      status = Unavailable();
    } else if (answered && client_done_ && inbox_.empty()) {
      status = grpc::Status::OK;
    }
    if (status) finished_ = true;
    return status;
  }

  // Starts what Plan decided outside mu_, then finishes if that is due.
  // Nothing touches the reactor after Finish.
  void Act(const Actions& a) {
    if (a.write) StartWrite(&on_wire_);
    if (a.read) StartRead(&incoming_);
    // Frames are shared out by identity, so that one identity's many streams
    // do not queue ahead of another's one.
    if (a.work) service_->workers_->Submit(entry_->owner, [this] { Work(); });
    if (a.flush) service_->workers_->Submit(entry_->owner, [this] { Flush(); });
    std::optional<grpc::Status> finish;
    {
      std::lock_guard<std::mutex> lock(mu_);
      --acting_;
      finish = FinishDue();
    }
    if (finish) End(*finish);
  }

  void Work() {
    v1::Frame frame;
    // The next frame stays in the inbox until the next Work, which cannot
    // start before this one ends; reads push to the inbox's back, which a
    // deque does without moving its elements. So a view is enough: a frame
    // may be 4 MB, and it was copied here for every frame, refused or not.
    std::string_view next_jpeg;
    Arrival arrival;
    {
      std::lock_guard<std::mutex> lock(mu_);
      frame = std::move(inbox_.front());
      inbox_.pop_front();
      arrival = arrivals_.front();
      arrivals_.pop_front();
      if (!inbox_.empty()) next_jpeg = inbox_.front().jpeg();
    }
    v1::PoseEstimate answer;
    bool answered = true;
    bool held = false;  // tracked, its answer held by the smoother
    std::vector<v1::PoseEstimate> final_answers;
    if (!arrival.admitted) {
      RefuseOverQuota(frame, &answer);
    } else {
      const uint32_t crc = Crc32(frame.jpeg());
      std::lock_guard<std::mutex> session_lock(entry_->mu);
      if (entry_->stream != this) {
        answered = false;  // taken over: the frame is the new stream's now
      } else if (const std::string* kept =
                     entry_->answers.Find(frame.frame_index(), crc)) {
        // Sent again after a lost answer: the same answer, and the filter
        // does not step twice.
        answer.ParseFromString(*kept);
      } else {
        held = Track(frame, crc, next_jpeg, arrival.at, &answer);
        if (lagged_) final_answers = TakeFinalAnswers(*entry_, false);
      }
    }
    Actions next;
    {
      std::lock_guard<std::mutex> lock(mu_);
      working_ = false;
      if (answered) {
        pending_.push_back({frame.frame_index(), !held, std::move(answer)});
        Deliver(std::move(final_answers));
      }
      next = Plan();
    }
    Act(next);
  }

  // The client has half-closed (or the stream is stopping): the frames whose
  // answers the smoother holds are answered with what followed them.
  void Flush() {
    std::vector<v1::PoseEstimate> final_answers;
    {
      std::lock_guard<std::mutex> session_lock(entry_->mu);
      // Taken over: the new stream's AcquireStream has answered them.
      if (entry_->stream == this)
        final_answers = TakeFinalAnswers(*entry_, true);
    }
    Actions next;
    {
      std::lock_guard<std::mutex> lock(mu_);
      working_ = false;
      flushed_ = true;
      Deliver(std::move(final_answers));
      // A slot left empty would be a frame never answered; none is, as the
      // smoother answers every frame it holds.
      next = Plan();
    }
    Act(next);
  }

  // The identity has sent more frames than its quota: the frame is refused
  // before anything is decoded, and the session stays as it was.
  void RefuseOverQuota(const v1::Frame& frame, v1::PoseEstimate* answer) {
    answer->set_frame_index(frame.frame_index());
    answer->mutable_error()->set_code(
        static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
    answer->mutable_error()->set_message(
        absl::StrCat("identity '", entry_->owner, "' is over its quota of ",
                     service_->frame_quota_->options().per_second,
                     " frames/s; send more slowly"));
    service_->metrics_->RecordFrameError("RESOURCE_EXHAUSTED");
    service_->metrics_->RecordLimitRefusal(
        "max_frames_per_second_per_identity");
  }

  // Tracks `frame` (its JPEG's CRC-32 `crc`, received at `arrived`) into
  // `answer`; the caller holds the session's lock. True when the answer is
  // held for smoothing instead (it comes from TakeFinalAnswers later).
  bool Track(const v1::Frame& frame, uint32_t crc, std::string_view next_jpeg,
             std::chrono::steady_clock::time_point arrived,
             v1::PoseEstimate* answer) {
    // A session may use the workers that no other frame is using now; a
    // frame on an over-share thread keeps to that thread, as its helpers
    // would run at normal priority.
    const int busy = ++service_->frames_in_work_;
    entry_->tracker->SetActiveThreads(
        WorkerPool::OnOverShareThread()
            ? 1
            : std::max(1, service_->workers_->size() / busy));
    absl::StatusOr<core::FrameResult> result = entry_->tracker->ProcessJpeg(
        frame.frame_index(), frame.jpeg(), next_jpeg);
    --service_->frames_in_work_;
    NoteFrameTracked();  // no heap trim while frames are being tracked
    if (WorkerPool::OnOverShareThread())
      service_->metrics_->RecordOverShareFrame();
    entry_->last_used = std::chrono::steady_clock::now();
    if (entry_->budget) {
      const int cap = entry_->budget->cap();
      if (result.ok() && cap < entry_->budget->max_particles())
        service_->metrics_->RecordShedding(entry_->budget->max_particles() -
                                           cap);
      const double latency_ms =
          std::chrono::duration<double, std::milli>(entry_->last_used - arrived)
              .count();
      entry_->tracker->SetParticleCap(entry_->budget->AfterFrame(latency_ms));
    }
    if (result.ok()) {
      if (lagged_) {
        entry_->held.push_back({frame.frame_index(), crc});
      } else {
        wire::FillEstimate(*result, answer);
        entry_->answers.Add(
            {frame.frame_index(), crc, answer->SerializeAsString()});
      }
      // The sessions-by-state gauge reads this without the session's lock; it
      // is refreshed by the reaper and at create and close, never from here:
      // counting takes the manager's lock, which is taken before a session's
      // lock elsewhere (ReapIdle, SaveSnapshots), so doing it while holding the
      // session's lock could deadlock.
      entry_->track_state.store(static_cast<int>(result->quality.state),
                                std::memory_order_relaxed);
      service_->metrics_->RecordFrame(*result);
      service_->sessions_->AfterFrame(entry_);
      return lagged_;
    }
    answer->set_frame_index(frame.frame_index());
    const grpc::Status s = ToGrpcStatus(result.status());
    answer->mutable_error()->set_code(static_cast<int>(s.error_code()));
    answer->mutable_error()->set_message(s.error_message());
    service_->metrics_->RecordFrameError(CodeName(s.error_code()));
    return false;
  }

  PoseTrackerService* service_;
  const std::string id_;  // the session's, as the client named it
  // Null when the session was refused; set before any other thread can see
  // the reactor (gRPC binds it after Track returns).
  std::shared_ptr<SessionEntry> entry_;
  std::mutex mu_;
  bool reading_ = false, working_ = false, writing_ = false;
  bool client_done_ = false, finished_ = false;
  // The session answers with a smoothing lag; flushed_: its held frames have
  // been answered (Flush), so nothing of this stream is held any more.
  bool lagged_ = false, flushed_ = false;
  // The identity's quota refused the last refused_in_a_row_ frames read; the
  // next read waits until a DelayedCalls callback clears read_paused_.
  bool read_paused_ = false;
  int refused_in_a_row_ = 0;
  int acting_ = 0;  // threads between a Plan and the end of its Act
  std::optional<grpc::Status> end_;  // a failure that ends the stream
  int64_t last_index_ = -1;          // of the last frame answered, for the log
  v1::Frame incoming_;               // the outstanding read's target
  std::deque<v1::Frame> inbox_;      // received, waiting to be tracked
  // When each inbox frame arrived (for the latency budget) and whether the
  // identity's frame quota admitted it then.
  struct Arrival {
    std::chrono::steady_clock::time_point at;
    bool admitted = false;
  };
  std::deque<Arrival> arrivals_;
  // Every frame read and processed, in order, with its answer once it has
  // one (at once, except a tracked frame of a lagged session).
  struct Slot {
    int64_t frame_index = 0;
    bool ready = false;
    v1::PoseEstimate answer;
  };
  std::deque<Slot> pending_;
  std::deque<v1::PoseEstimate> outbox_;  // answers waiting to be written
  v1::PoseEstimate on_wire_;             // the answer being written
};

// A stream that ends at once with a status.
class RefusedStream final
    : public grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate> {
 public:
  explicit RefusedStream(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

PoseTrackerService::PoseTrackerService(
    SessionManager* sessions, WorkerPool* workers, WorkerPool* creators,
    int max_pending_creates, ServerMetrics* metrics,
    const TokenAuthenticator* authenticator, IdentityRateQuota* frame_quota,
    IdentityRateQuota* create_quota, std::chrono::milliseconds quota_pause)
    : sessions_(sessions),
      workers_(workers),
      creators_(creators),
      max_pending_creates_(max_pending_creates),
      metrics_(metrics),
      authenticator_(authenticator),
      frame_quota_(frame_quota),
      create_quota_(create_quota),
      quota_pause_(quota_pause) {}

std::chrono::milliseconds PoseTrackerService::ReadPauseAfter(
    int streak) const {
  if (streak <= 0 || quota_pause_.count() <= 0 || frame_quota_ == nullptr ||
      frame_quota_->options().per_second <= 0)
    return std::chrono::milliseconds(0);
  // One frame interval of the quota, doubled for every further refusal.
  const double interval_ms = 1000 / frame_quota_->options().per_second;
  const double pause_ms = interval_ms * std::pow(2.0, std::min(streak - 1, 30));
  return std::chrono::milliseconds(static_cast<int64_t>(std::ceil(
      std::min(pause_ms, static_cast<double>(quota_pause_.count())))));
}

grpc::ServerUnaryReactor* PoseTrackerService::RefuseCreation(
    grpc::CallbackServerContext* ctx, const std::string& identity,
    const grpc::Status& status) {
  bool pause = false;
  if (quota_pause_.count() > 0 && !draining_) {
    std::lock_guard<std::mutex> lock(mu_);
    int& paused = paused_refusals_[identity];  // inserted as 0: pauses
    pause = paused < kMaxPausedRefusals;
    paused += pause;
  }
  if (!pause) return FinishUnary(ctx, status);
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  delayed_.At(std::chrono::steady_clock::now() + quota_pause_,
              [this, reactor, identity, status] {
                {
                  std::lock_guard<std::mutex> lock(mu_);
                  if (--paused_refusals_[identity] == 0)
                    paused_refusals_.erase(identity);
                }
                reactor->Finish(status);
              });
  return reactor;
}

bool PoseTrackerService::AdmitFrame(const std::string& identity) {
  return frame_quota_ == nullptr ||
         frame_quota_->TryTake(identity, IdentityRateQuota::Clock::now());
}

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
  // Charged before the call queues, so that a churning identity's excess
  // costs nothing and never takes a place among the pending creations (no
  // log line either: the counter says it).
  if (create_quota_ != nullptr &&
      !create_quota_->TryTake(*who, IdentityRateQuota::Clock::now())) {
    metrics_->RecordLimitRefusal("max_creates_per_second_per_identity");
    return RefuseCreation(
        ctx, *who,
        grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                     absl::StrCat("identity '", *who, "' is over its quota of ",
                                  create_quota_->options().per_second,
                                  " session creations/s; retry in a "
                                  "moment")));
  }
  if (pending_creates_.fetch_add(1) >= max_pending_creates_) {
    pending_creates_.fetch_sub(1);
    LogLine("CreateSession refused: too many creations waiting");
    metrics_->RecordLimitRefusal("max_pending_creates");
    return FinishUnary(
        ctx, grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          absl::StrCat(max_pending_creates_,
                                       " sessions are being created; retry "
                                       "in a moment")));
  }
  // The request and response live until Finish; the reactor may be finished
  // from any thread.
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  creators_->Submit([this, reactor, request, response, owner = *who] {
    const grpc::Status status =
        draining_ ? grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 "server is shutting down")
                  : CreateNow(*request, owner, response);
    pending_creates_.fetch_sub(1);
    reactor->Finish(status);
  });
  return reactor;
}

grpc::Status PoseTrackerService::CreateNow(
    const v1::CreateSessionRequest& request, const std::string& owner,
    v1::Session* response) {
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      sessions_->Create(request, owner);
  if (!entry.ok()) {
    LogLine(absl::StrCat("CreateSession refused: ", entry.status().message()));
    if (const std::optional<std::string> limit = RefusingLimit(entry.status()))
      metrics_->RecordLimitRefusal(*limit);
    return ToGrpcStatus(entry.status());
  }
  DescribeSession(**entry, response);
  ReleaseFreedMemory();  // what learning the background needed for a moment
  LogLine(absl::StrCat("session ", response->session_id(), " ready (",
                       core::AlgorithmName((*entry)->algorithm), ", model ",
                       request.motion_model(), ")"));
  metrics_->SetActiveSessions(sessions_->active_sessions());
  metrics_->SetSessionsByTrackState(sessions_->sessions_by_track_state());
  return grpc::Status::OK;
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
  return new TrackReactor(this, id, *who);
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
  metrics_->SetSessionsByTrackState(sessions_->sessions_by_track_state());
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
  delayed_.Flush();  // paused refusals are answered, paused streams end
  std::vector<TrackReactor*> waiting, holding;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (TrackReactor* r : streams_) {
      switch (r->ForDrain()) {
        case TrackReactor::DrainStep::kClaimed:
          waiting.push_back(r);
          break;
        case TrackReactor::DrainStep::kFlush:
          holding.push_back(r);
          break;
        case TrackReactor::DrainStep::kNone:
          break;
      }
    }
  }
  // Claimed reactors cannot reach OnDone before their Finish, nor flushing
  // ones while they count as acting, so they are alive here.
  for (TrackReactor* r : waiting) r->End(TrackReactor::Unavailable());
  for (TrackReactor* r : holding) r->FlushForDrain();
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
