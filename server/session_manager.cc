#include "server/session_manager.h"

#include <algorithm>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/formats/jpeg_decoder.h"
#include "proto/proto_conversion.h"
#include "server/limit_refusal.h"
#include "server/log.h"
#include "server/redis_snapshot_store.h"
#include "server/server_metrics.h"
#include "server/session_snapshot.h"

namespace posestream::server {
namespace {

constexpr std::size_t kMaxSessionIdLength = 128;

bool ValidSessionId(const std::string& id) {
  if (id.empty() || id.size() > kMaxSessionIdLength) return false;
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
          c == '.'))
      return false;
  }
  return true;
}

}  // namespace

absl::Status SessionManager::Options::Validate() const {
  if (max_sessions < 1 || max_sessions > 100000)
    return absl::InvalidArgumentError("max_sessions must be in 1..100000");
  if (session_ttl.count() < 1)
    return absl::InvalidArgumentError("session_ttl must be positive");
  if (max_background_frames < 1 || max_background_frames > 1000) {
    return absl::InvalidArgumentError(
        "max_background_frames must be in 1..1000");
  }
  if (max_particles < 1 || max_particles > 100000)
    return absl::InvalidArgumentError("max_particles must be in 1..100000");
  if (snapshot_every_frames < 0)
    return absl::InvalidArgumentError(
        "snapshot_every_frames must not be negative");
  if (max_sessions_per_identity < 1 || max_sessions_per_identity > 100000)
    return absl::InvalidArgumentError(
        "max_sessions_per_identity must be in 1..100000");
  if (answers_kept < 1 || answers_kept > 1024)
    return absl::InvalidArgumentError("answers_kept must be in 1..1024");
  if (max_smoothing_lag < 0 ||
      max_smoothing_lag > core::FixedLagSmoother::kMaxLag)
    return absl::InvalidArgumentError(
        absl::StrCat("max_smoothing_lag must be in 0..",
                     core::FixedLagSmoother::kMaxLag));
  if (max_prediction_steps < 1 ||
      max_prediction_steps > core::SessionConfig::kMaxPredictionSteps)
    return absl::InvalidArgumentError(
        absl::StrCat("max_prediction_steps must be in 1..",
                     core::SessionConfig::kMaxPredictionSteps));
  if (session_threads < 0 || session_threads > 64)
    return absl::InvalidArgumentError("session_threads must be in 0..64");
  if (!snapshot_dir.empty() && !snapshot_store.empty())
    return absl::InvalidArgumentError(
        "give a snapshot directory or a snapshot store, not both");
  if (!snapshot_store.empty()) {
    if (absl::StatusOr<RedisAddress> a = ParseRedisUrl(snapshot_store); !a.ok())
      return a.status();
  }
  if (snapshot_key_prefix.size() > 256)
    return absl::InvalidArgumentError(
        "snapshot_key_prefix must be at most 256 bytes");
  if (snapshot_store_timeout.count() < 1 ||
      snapshot_store_timeout.count() > 600000)
    return absl::InvalidArgumentError(
        "snapshot_store_timeout must be in 1 ms..600 s");
  if (snapshot_drain_timeout.count() < 0)
    return absl::InvalidArgumentError(
        "snapshot_drain_timeout must not be negative");
  if (max_pending_snapshots < 1 || max_pending_snapshots > 1000000)
    return absl::InvalidArgumentError(
        "max_pending_snapshots must be in 1..1000000");
  if (absl::Status s = budget.Validate(); !s.ok()) return s;
  return jpeg.Validate();
}

SessionManager::SessionManager(const Options& options,
                               std::map<std::string, core::MotionModel> models,
                               ServerMetrics* metrics,
                               std::unique_ptr<SnapshotStore> store)
    : options_(options),
      models_(std::move(models)),
      metrics_(metrics),
      store_(std::move(store)) {
  // A model's fingerprint serializes the whole model: once, not per snapshot.
  for (const auto& [name, model] : models_)
    model_crc_[name] = ModelFingerprint(model);
  if (store_ != nullptr) {
    SnapshotWriter::Options w;
    w.max_pending = options_.max_pending_snapshots;
    writer_ = std::make_unique<SnapshotWriter>(store_.get(), metrics_, w);
  }
}

SessionManager::~SessionManager() = default;

std::string SessionManager::snapshot_store_name() const {
  return store_ != nullptr ? store_->Describe() : "none";
}

absl::StatusOr<std::unique_ptr<core::TrackingSession>>
SessionManager::BuildTracker(const v1::CreateSessionRequest& request,
                             core::Algorithm* algorithm) const {
  const auto model = models_.find(request.motion_model());
  if (model == models_.end()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown motion model '", request.motion_model().substr(0, 64), "'"));
  }
  absl::StatusOr<core::Calibration> camera = wire::FromProto(request.camera());
  if (!camera.ok()) return camera.status();
  absl::StatusOr<core::ParticleFilter::Options> filter =
      wire::FilterOptionsFromProto(request.tracker(), options_.max_particles);
  if (!filter.ok()) return filter.status();
  if (request.background_jpeg_size() < 1 ||
      request.background_jpeg_size() > options_.max_background_frames) {
    return absl::InvalidArgumentError(absl::StrCat(
        "give 1..", options_.max_background_frames, " background JPEGs, got ",
        request.background_jpeg_size()));
  }
  core::SessionConfig config;
  config.evidence.background.max_frames = options_.max_background_frames;
  // One decoded background frame at a time: 60 of them would be 55 MB.
  core::JpegDecoder decoder(options_.jpeg);
  // The background is learned on the evidence grid, from JPEGs decoded reduced
  // as the session's frames will be.
  core::BackgroundModel::Builder background(config.evidence.GridBackground());
  for (int i = 0; i < request.background_jpeg_size(); ++i) {
    absl::StatusOr<cv::Mat> frame = decoder.Decode(
        request.background_jpeg(i), cv::Size(camera->width, camera->height),
        config.evidence.reduction);
    if (!frame.ok())
      return absl::InvalidArgumentError(
          absl::StrCat("background frame ", i, ": ", frame.status().message()));
    if (absl::Status s = background.Add(*frame); !s.ok()) return s;
  }
  absl::StatusOr<std::unique_ptr<core::BackgroundModel>> background_model =
      background.Build();
  if (!background_model.ok()) return background_model.status();
  config.camera = *camera;
  config.model = model->second;
  config.filter = *filter;
  config.filter.threads = std::max(1, options_.session_threads);
  config.jpeg = options_.jpeg;
  config.max_prediction_steps = options_.max_prediction_steps;
  const int lag = request.tracker().smoothing_lag();
  // Under answers_kept: a client resending after a reconnect finds the held
  // frames' answers among the kept ones.
  const int max_lag =
      std::min(options_.max_smoothing_lag, options_.answers_kept - 1);
  if (lag < 0 || lag > max_lag)
    return absl::InvalidArgumentError(absl::StrCat(
        "tracker.smoothing_lag must be in 0..", max_lag,
        " (--max_smoothing_lag, and under --answers_kept), got ", lag));
  if (lag > 0 && options_.snapshot_every_frames > 0)
    return absl::FailedPreconditionError(
        "tracker.smoothing_lag needs a server without "
        "--snapshot_every_frames: a periodic snapshot does not carry the "
        "frames whose answers are held");
  config.smoothing_lag = lag;
  if (request.has_initial_pose()) {
    absl::StatusOr<core::Joints> pose =
        wire::JointsFromProto(request.initial_pose());
    if (!pose.ok())
      return absl::InvalidArgumentError(
          absl::StrCat("initial_pose: ", pose.status().message()));
    config.initial_pose = *pose;
  }
  absl::StatusOr<std::unique_ptr<core::TrackingSession>> tracker =
      core::TrackingSession::Create(config, std::move(*background_model));
  if (!tracker.ok()) return tracker.status();
  if (algorithm != nullptr) *algorithm = filter->algorithm;
  return tracker;
}

absl::StatusOr<std::shared_ptr<SessionEntry>> SessionManager::Create(
    const v1::CreateSessionRequest& request, const std::string& owner) {
  std::string fingerprint;
  request.SerializeToString(&fingerprint);
  if (!request.session_id().empty()) {
    if (!ValidSessionId(request.session_id())) {
      return absl::InvalidArgumentError(
          "session_id must be 1-128 characters of [A-Za-z0-9._-]");
    }
    // A client repeating its create after a hand-over gets the session back.
    RestoreOnUse(request.session_id());
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = sessions_.find(request.session_id());
    if (it != sessions_.end()) {
      if (it->second->request_fingerprint == fingerprint &&
          it->second->owner == owner)
        return it->second;
      return absl::AlreadyExistsError(absl::StrCat(
          "session ", request.session_id(), " exists with another request"));
    }
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (absl::Status s = RoomFor(owner); !s.ok()) return s;
  }
  core::Algorithm algorithm;
  absl::StatusOr<std::unique_ptr<core::TrackingSession>> tracker =
      BuildTracker(request, &algorithm);
  if (!tracker.ok()) return tracker.status();
  auto entry = std::make_shared<SessionEntry>();
  entry->answers = AnswerHistory(options_.answers_kept);
  entry->request_fingerprint = std::move(fingerprint);
  entry->owner = owner;
  entry->model_crc = model_crc_.at(request.motion_model());
  entry->algorithm = algorithm;
  entry->tracker = std::move(*tracker);
  if (options_.budget.enabled()) {
    entry->budget.emplace(options_.budget,
                          entry->tracker->filter().options().num_particles);
  }
  entry->last_used = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  if (absl::Status s = RoomFor(owner); !s.ok()) return s;
  if (request.session_id().empty()) {
    std::random_device rd;
    do {
      entry->id = absl::StrFormat("s-%d-%08x", next_id_++, rd());
    } while (sessions_.count(entry->id));
  } else {
    entry->id = request.session_id();
    const auto it = sessions_.find(
        entry->id);  // a concurrent identical create won the race
    if (it != sessions_.end()) {
      if (it->second->request_fingerprint == entry->request_fingerprint)
        return it->second;
      return absl::AlreadyExistsError(
          absl::StrCat("session ", entry->id, " exists with another request"));
    }
  }
  if (entry->budget) StartWhereTheOthersAre(&*entry);
  sessions_[entry->id] = entry;
  return entry;
}

void SessionManager::StartWhereTheOthersAre(SessionEntry* entry) const {
  // The mean cap of the budgeted sessions, read without their locks: a hint.
  int64_t sum = 0;
  int budgeted = 0;
  for (const auto& [id, other] : sessions_) {
    if (!other->budget) continue;
    sum += other->budget->cap();
    ++budgeted;
  }
  if (budgeted == 0) return;
  const int cap = static_cast<int>(sum / budgeted);
  entry->budget->StartAt(cap);
  entry->tracker->SetParticleCap(entry->budget->cap());
}

absl::Status SessionManager::RoomFor(const std::string& owner) const {
  if (static_cast<int>(sessions_.size()) >= options_.max_sessions) {
    return LimitRefusal("max_sessions",
                        absl::StrCat("the server holds its limit of ",
                                     options_.max_sessions, " sessions"));
  }
  if (owner.empty()) return absl::OkStatus();
  int held = 0;
  for (const auto& [id, entry] : sessions_) held += entry->owner == owner;
  if (held >= options_.max_sessions_per_identity) {
    return LimitRefusal(
        "max_sessions_per_identity",
        absl::StrCat("identity '", owner, "' holds its limit of ",
                     options_.max_sessions_per_identity,
                     " sessions; close one first"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<SessionEntry>> SessionManager::Get(
    const std::string& id, const std::string& owner) {
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry =
      Take(id, owner, /*remove=*/false);
  if (entry.ok() || !RestoreOnUse(id)) return entry;
  return Take(id, owner, /*remove=*/false);
}

bool SessionManager::RestoreOnUse(const std::string& id) {
  if (writer_ == nullptr || !ValidSessionId(id)) return false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (sessions_.count(id)) return false;
  }
  return RestoreFromStore(id);
}

absl::StatusOr<std::string> SessionManager::ReadSnapshot(
    const std::string& id) const {
  if (std::optional<SnapshotWriter::Pending> p = writer_->Peek(id)) {
    if (p->removal())
      return absl::NotFoundError(absl::StrCat("session ", id, " was removed"));
    return p->encode();
  }
  return store_->Get(id);
}

bool SessionManager::RestoreFromStore(const std::string& id) {
  absl::StatusOr<std::string> bytes = ReadSnapshot(id);
  if (!bytes.ok()) {
    if (absl::IsNotFound(bytes.status())) return false;
    if (absl::IsResourceExhausted(bytes.status())) {
      Refuse(id, bytes.status());
    } else {
      // The store is unreachable: the session cannot be resumed here now.
      metrics_->RecordSnapshotStoreError("read");
      LogLine(absl::StrCat("snapshot of session ", id,
                           " not read: ", bytes.status().ToString()));
    }
    return false;
  }
  const absl::Status s = RestoreSnapshot(id, *bytes);
  if (s.ok()) {
    metrics_->RecordSnapshotRestored();
    writer_->Remove(id);  // taken in: the live session is its truth now
    return true;
  }
  // A concurrent call restored it first.
  if (absl::IsAlreadyExists(s)) return true;
  if (absl::IsResourceExhausted(s)) {  // sound, but no room now: keep it
    LogLine(absl::StrCat("session ", id, " not restored: ", s.ToString()));
    return false;
  }
  Refuse(id, s);
  return false;
}

void SessionManager::Refuse(const std::string& id,
                            const absl::Status& why) const {
  metrics_->RecordSnapshotRefused();
  LogLine(absl::StrCat("snapshot of session ", id.substr(0, 128), " in ",
                       store_->Describe(), " refused: ", why.ToString()));
  if (const absl::Status s = store_->SetAside(id); !s.ok()) {
    metrics_->RecordSnapshotStoreError("remove");
    LogLine(absl::StrCat("refused snapshot of session ", id.substr(0, 128),
                         " not set aside: ", s.ToString()));
  }
}

absl::StatusOr<std::shared_ptr<SessionEntry>> SessionManager::Close(
    const std::string& id, const std::string& owner) {
  RestoreOnUse(id);  // so that its snapshot goes too
  return Take(id, owner, /*remove=*/true);
}

absl::StatusOr<std::shared_ptr<SessionEntry>> SessionManager::Take(
    const std::string& id, const std::string& owner, bool remove) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = sessions_.find(id);
  // Another identity's session does not exist for this caller.
  if (it == sessions_.end() || it->second->owner != owner) {
    return absl::NotFoundError(
        absl::StrCat("no session '", id.substr(0, 128), "'"));
  }
  std::shared_ptr<SessionEntry> entry = it->second;
  if (remove) {
    sessions_.erase(it);
    ForgetSnapshot(id);
  }
  return entry;
}

absl::StatusOr<std::shared_ptr<SessionEntry>> SessionManager::AcquireStream(
    const std::string& id, const std::string& owner, StreamHolder* stream) {
  absl::StatusOr<std::shared_ptr<SessionEntry>> entry = Get(id, owner);
  if (!entry.ok()) return entry.status();
  std::function<void()> end_superseded;
  {
    std::lock_guard<std::mutex> lock((*entry)->mu);
    if ((*entry)->stream != nullptr) {
      end_superseded = (*entry)->stream->Supersede();
      // The old stream's held frames: answered to whoever resends them.
      TakeFinalAnswers(**entry, /*flush=*/true);
    }
    (*entry)->stream = stream;
    (*entry)->last_used = std::chrono::steady_clock::now();
  }
  if (end_superseded) end_superseded();
  return entry;
}

std::vector<v1::PoseEstimate> TakeFinalAnswers(SessionEntry& entry,
                                               bool flush) {
  std::vector<v1::PoseEstimate> out;
  std::vector<core::FrameResult> final = flush
                                             ? entry.tracker->FlushSmoothed()
                                             : entry.tracker->TakeSmoothed();
  for (const core::FrameResult& r : final) {
    // Final answers come in the order their frames were tracked.
    while (!entry.held.empty() && entry.held.front().first < r.frame_index)
      entry.held.pop_front();
    uint32_t crc = 0;
    if (!entry.held.empty() && entry.held.front().first == r.frame_index) {
      crc = entry.held.front().second;
      entry.held.pop_front();
    }
    v1::PoseEstimate& answer = out.emplace_back();
    wire::FillEstimate(r, &answer);
    entry.answers.Add({r.frame_index, crc, answer.SerializeAsString()});
  }
  return out;
}

void SessionManager::ReleaseStream(const std::shared_ptr<SessionEntry>& entry,
                                   const StreamHolder* stream) {
  std::lock_guard<std::mutex> lock(entry->mu);
  if (entry->stream != stream) return;  // taken over: not ours to release
  // Frames whose answers the stream did not write wait among the kept
  // answers for the client's next stream.
  TakeFinalAnswers(*entry, /*flush=*/true);
  entry->stream = nullptr;
  entry->last_used = std::chrono::steady_clock::now();
}

int SessionManager::ReapIdle(std::chrono::steady_clock::time_point now) {
  std::lock_guard<std::mutex> lock(mu_);
  int reaped = 0;
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    bool idle;
    {
      std::lock_guard<std::mutex> entry_lock(it->second->mu);
      idle = it->second->stream == nullptr &&
             now - it->second->last_used > options_.session_ttl;
    }
    if (idle) {
      ForgetSnapshot(it->first);
      it = sessions_.erase(it);
      ++reaped;
    } else {
      ++it;
    }
  }
  return reaped;
}

std::vector<std::string> SessionManager::ModelNames() const {
  std::vector<std::string> names;
  for (const auto& [name, model] : models_) names.push_back(name);
  return names;
}

int SessionManager::active_sessions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(sessions_.size());
}

std::array<int, 3> SessionManager::sessions_by_track_state() const {
  std::array<int, 3> count{};
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [id, entry] : sessions_) {
    const int state = entry->track_state.load(std::memory_order_relaxed);
    if (state >= 0 && state < 3) ++count[state];
  }
  return count;
}

SnapshotWriter::Encoder SessionManager::CaptureSnapshot(
    const std::shared_ptr<SessionEntry>& entry) const {
  // What changes with each frame is copied now; what never changes (the id,
  // owner and request, which with its background JPEGs is most of the bytes)
  // is read through the entry when the writer encodes.
  struct Capture {
    std::shared_ptr<const SessionEntry> entry;
    std::string last_answer;
    uint32_t last_frame_crc;
    core::SessionState state;
  };
  // Only the last answer: the frames before it were answered before the
  // server stopped taking them (a drain answers what it tracked).
  const AnswerHistory::Answer* last = entry->answers.newest();
  auto c = std::make_shared<const Capture>(
      Capture{entry, last ? last->answer : std::string(),
              last ? last->jpeg_crc : 0u, entry->tracker->ExportState()});
  return [c] {
    snapshot::v1::SessionSnapshot s;
    s.set_session_id(c->entry->id);
    s.set_owner(c->entry->owner);
    s.set_model_crc32(c->entry->model_crc);
    s.set_last_answer(c->last_answer);
    s.set_last_frame_crc32(c->last_frame_crc);
    FillSnapshotState(c->state, &s);
    return EncodeSnapshotFile(s, c->entry->request_fingerprint);
  };
}

void SessionManager::ForgetSnapshot(const std::string& id) const {
  if (writer_ != nullptr) writer_->Remove(id);
}

void SessionManager::AfterFrame(
    const std::shared_ptr<SessionEntry>& entry) const {
  const int k = options_.snapshot_every_frames;
  if (writer_ == nullptr || k <= 0 ||
      entry->tracker->frames_processed() % k != 0)
    return;
  const auto start = std::chrono::steady_clock::now();
  writer_->Write(entry->id, CaptureSnapshot(entry));
  metrics_->RecordSnapshotCaptured(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count());
}

int SessionManager::FlushSnapshots(std::chrono::milliseconds timeout) {
  return writer_ != nullptr ? writer_->Flush(timeout) : 0;
}

int SessionManager::SaveSnapshots() {
  if (writer_ == nullptr) return 0;
  std::vector<std::shared_ptr<SessionEntry>> entries;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [id, entry] : sessions_) entries.push_back(entry);
  }
  int queued = 0;
  for (const auto& entry : entries) {
    SnapshotWriter::Encoder encode;
    {
      std::lock_guard<std::mutex> entry_lock(entry->mu);
      // A stream still open past the grace may leave held frames: answered
      // now, so that the snapshot's last answer is its last frame's.
      TakeFinalAnswers(*entry, /*flush=*/true);
      encode = CaptureSnapshot(entry);
    }
    if (writer_->Write(entry->id, std::move(encode))) ++queued;
  }
  const int left = writer_->Flush(options_.snapshot_drain_timeout);
  if (left > 0) {
    LogLine(absl::StrCat(left, " session snapshot(s) not written to ",
                         store_->Describe(), " within ",
                         options_.snapshot_drain_timeout.count(),
                         " ms: those sessions are lost"));
  }
  return std::max(0, queued - left);
}

int SessionManager::RestoreSnapshots() {
  if (writer_ == nullptr) return 0;
  absl::StatusOr<std::vector<std::string>> ids = store_->List();
  if (!ids.ok()) {
    metrics_->RecordSnapshotStoreError("read");
    LogLine(absl::StrCat("snapshots not listed: ", ids.status().ToString()));
    return 0;
  }
  int restored = 0;
  for (const std::string& id : *ids) {
    if (!ValidSessionId(id)) {
      Refuse(id, absl::DataLossError("not a valid session id"));
    } else if (RestoreFromStore(id)) {
      ++restored;
    }
  }
  return restored;
}

absl::Status SessionManager::RestoreSnapshot(const std::string& id,
                                             const std::string& bytes) {
  absl::StatusOr<snapshot::v1::SessionSnapshot> s = DecodeSnapshotFile(bytes);
  if (!s.ok()) return s.status();
  // A snapshot filed under another session's key must not become it.
  if (s->session_id() != id)
    return absl::DataLossError("snapshot: it is of another session");
  v1::CreateSessionRequest request;
  if (!request.ParseFromString(s->create_request()))
    return absl::DataLossError("snapshot: the session request does not parse");
  const auto model = model_crc_.find(request.motion_model());
  if (model == model_crc_.end() || model->second != s->model_crc32()) {
    return absl::FailedPreconditionError(
        absl::StrCat("motion model '", request.motion_model().substr(0, 64),
                     "' is missing or not the one the session used"));
  }
  absl::StatusOr<core::SessionState> state = SessionStateOf(*s);
  if (!state.ok()) return state.status();
  core::Algorithm algorithm;
  absl::StatusOr<std::unique_ptr<core::TrackingSession>> tracker =
      BuildTracker(request, &algorithm);
  if (!tracker.ok()) return tracker.status();
  if (absl::Status st = (*tracker)->RestoreState(*state); !st.ok()) return st;
  auto entry = std::make_shared<SessionEntry>();
  entry->id = s->session_id();
  entry->owner = s->owner();  // its identity goes with it
  entry->model_crc = s->model_crc32();
  entry->request_fingerprint = s->create_request();
  entry->answers = AnswerHistory(options_.answers_kept);
  if (!s->last_answer().empty()) {
    entry->answers.Add(
        {state->last_frame_index, s->last_frame_crc32(), s->last_answer()});
  }
  entry->track_state = static_cast<int>((*tracker)->monitor_state().state);
  entry->algorithm = algorithm;
  entry->tracker = std::move(*tracker);
  if (options_.budget.enabled()) {
    entry->budget.emplace(options_.budget,
                          entry->tracker->filter().options().num_particles);
  }
  entry->last_used = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  if (static_cast<int>(sessions_.size()) >= options_.max_sessions)
    return LimitRefusal("max_sessions", "the session limit is reached");
  if (!sessions_.emplace(entry->id, entry).second)
    return absl::AlreadyExistsError("a session of that id is live");
  LogLine(absl::StrCat("session ", entry->id, " restored at frame ",
                       state->last_frame_index));
  return absl::OkStatus();
}

void DescribeSession(SessionEntry& entry, v1::Session* out) {
  std::lock_guard<std::mutex> lock(entry.mu);
  out->set_session_id(entry.id);
  out->set_algorithm(wire::AlgorithmToProto(entry.algorithm));
  out->set_frames_processed(entry.tracker->frames_processed());
  out->set_frames_failed(entry.tracker->frames_failed());
  out->set_last_frame_index(entry.tracker->last_frame_index());
  const core::TrackMonitorState& m = entry.tracker->monitor_state();
  out->set_track_state(wire::TrackStateToProto(m.state));
  out->set_reacquisitions(m.reacquisitions);
  out->set_frames_lost(m.frames_lost);
}

}  // namespace posestream::server
