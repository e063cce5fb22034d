#ifndef POSESTREAM_SERVER_SESSION_MANAGER_H_
#define POSESTREAM_SERVER_SESSION_MANAGER_H_

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/tracking_session.h"
#include "posestream/v1/tracker.pb.h"
#include "server/answer_history.h"
#include "server/particle_budget.h"
#include "server/snapshot_store.h"
#include "server/snapshot_writer.h"
#include "server/stream_holder.h"

namespace posestream::server {

class ServerMetrics;

// One client session: its tracker and counters. `mu` guards the tracker, the
// answers and `stream`. The first four fields never change once the entry is
// in the manager's map: the snapshot writer reads them without the lock.
struct SessionEntry {
  std::string id;
  std::string request_fingerprint;  // the CreateSessionRequest, for idempotency
  std::string owner;  // identity of the creator ("" without authentication)
  uint32_t model_crc = 0;  // ModelFingerprint of its motion model
  // The answers to the last tracked frames, sent again when a client resends
  // such a frame after losing its answer.
  AnswerHistory answers;
  core::Algorithm algorithm = core::Algorithm::kIcpf;
  std::mutex mu;
  std::unique_ptr<core::TrackingSession> tracker;
  // The stream that may track frames now; null when none has the session.
  StreamHolder* stream = nullptr;
  std::chrono::steady_clock::time_point last_used;
  // The track state of the last answer (a core::TrackState), readable
  // without the session's lock, for the sessions-by-state gauge.
  std::atomic<int> track_state{0};
  // The latency budget's particle cap (--frame_budget_ms); empty when off.
  std::optional<ParticleBudget> budget;
  // With a smoothing lag: the frames tracked whose answers the tracker still
  // holds, oldest first (index, CRC-32 of the JPEG), to keep their answers
  // under the right key once they are final.
  std::deque<std::pair<int64_t, uint32_t>> held;
};

// With the entry's lock held: the answers that the entry's tracker has made
// final (all it holds when `flush`, as when a stream ends), in frame order,
// now also among the kept answers.
std::vector<v1::PoseEstimate> TakeFinalAnswers(SessionEntry& entry,
                                               bool flush);

class SessionManager {
 public:
  struct Options {
    int max_sessions = 16;
    // Sessions one identity may hold; the anonymous identity "" (a server
    // without tokens) is bounded by max_sessions only.
    int max_sessions_per_identity = 8;
    // Answers kept per session for frames sent again (AnswerHistory): at least
    // the frames a client has in flight (posestream's --window, 4 by default).
    int answers_kept = 16;
    std::chrono::milliseconds session_ttl{300000};
    int max_background_frames = 120;
    int max_particles = 5000;
    // Largest TrackerConfig.smoothing_lag a session may ask for (0: none).
    // Each lag frame holds one more particle set (60-90 KB at 500
    // particles), and a client resending after a reconnect finds the held
    // frames' answers among the kept ones, so a session's lag also stays
    // under answers_kept. Refused while snapshot_every_frames is set: a
    // periodic snapshot does not carry the held frames.
    int max_smoothing_lag = 10;
    // core::SessionConfig::max_prediction_steps of every session: a frame
    // whose index jumps further ahead is predicted this many steps, which
    // bounds what one frame costs (a step is one prediction per candidate).
    int max_prediction_steps = 30;
    // Sessions shed particles while their answers come later than this.
    ParticleBudget::Options budget;
    // Threads one session's filter may use (0: as many as the server has
    // workers); the service lends them to a session only while fewer
    // sessions are busy than there are workers.
    int session_threads = 1;
    // Largest snapshot read back (a session's request with 120 background
    // JPEGs is a few MB).
    std::size_t max_snapshot_bytes = 256u << 20;
    // Where sessions are snapshotted (on drain, and every
    // snapshot_every_frames tracked frames when that is not 0) and restored
    // from: a directory (snapshot_dir) or a Redis server (snapshot_store,
    // redis://HOST:PORT/DB, keys snapshot_key_prefix + ID that expire after
    // session_ttl); at most one. Neither keeps sessions in memory only.
    std::string snapshot_dir;
    std::string snapshot_store;
    std::string snapshot_key_prefix = "posestream:snapshot:";
    // Connecting to the store and each of its commands.
    std::chrono::milliseconds snapshot_store_timeout{2000};
    // How long a drain waits for its snapshots to be written.
    std::chrono::milliseconds snapshot_drain_timeout{10000};
    // Sessions whose snapshot (or removal) may wait for the store at once;
    // beyond that requests are dropped and counted.
    int max_pending_snapshots = 1024;
    int snapshot_every_frames = 0;
    // Restore every snapshot at start (a directory of this server's own).
    // Off for a store shared by a fleet, where the files of sessions live on
    // other replicas must stay there: a session is then restored when a call
    // first names it (as after a hand-over), which is always done.
    bool restore_on_start = true;
    core::JpegDecoder::Options jpeg;
    absl::Status Validate() const;
  };

  // `models` by name (file name without .model). `store` (may be null: no
  // snapshots) is where sessions are snapshotted; `metrics` must outlive the
  // manager.
  SessionManager(const Options& options,
                 std::map<std::string, core::MotionModel> models,
                 ServerMetrics* metrics,
                 std::unique_ptr<SnapshotStore> store = nullptr);
  ~SessionManager();

  // Idempotent for an identical request with the same id; ALREADY_EXISTS
  // otherwise.
  // `owner` is the caller's identity: a session is visible to its owner only
  // (NOT_FOUND for anyone else).
  absl::StatusOr<std::shared_ptr<SessionEntry>> Create(
      const v1::CreateSessionRequest& request, const std::string& owner = "");
  absl::StatusOr<std::shared_ptr<SessionEntry>> Get(
      const std::string& id, const std::string& owner = "");
  absl::StatusOr<std::shared_ptr<SessionEntry>> Close(
      const std::string& id, const std::string& owner = "");
  // Gives the session to `stream`. A stream that still has it is superseded
  // (StreamHolder::Supersede), and ended when it has nothing in flight.
  absl::StatusOr<std::shared_ptr<SessionEntry>> AcquireStream(
      const std::string& id, const std::string& owner, StreamHolder* stream);
  // Lets go of the session if `stream` still has it.
  void ReleaseStream(const std::shared_ptr<SessionEntry>& entry,
                     const StreamHolder* stream);
  // Drops sessions idle (and not streaming) for longer than the TTL; returns
  // how many.
  int ReapIdle(std::chrono::steady_clock::time_point now);

  std::vector<std::string> ModelNames() const;

  // Snapshots (see session_snapshot.h), one per session in the store; all do
  // nothing without one. They are written by a SnapshotWriter, off the
  // frame's path.
  // Every session (taking each one's lock), then waits up to
  // snapshot_drain_timeout for the writes; returns how many were written
  // (errors are logged and counted).
  int SaveSnapshots();
  // After a tracked frame, with the entry's lock held: the periodic snapshot,
  // handed to the writer.
  void AfterFrame(const std::shared_ptr<SessionEntry>& entry) const;
  // Restores every snapshot in the store and removes it. One that is damaged
  // or no longer fits (another model, an invalid request) is logged, counted
  // and set aside (SnapshotStore::SetAside); the others are still restored.
  // Returns how many sessions were restored.
  int RestoreSnapshots();
  // Waits until the writer has nothing pending (or `timeout`); returns how
  // many snapshots are left unwritten.
  int FlushSnapshots(std::chrono::milliseconds timeout);
  bool has_snapshot_store() const { return store_ != nullptr; }
  std::string snapshot_store_name() const;
  int active_sessions() const;
  // Sessions by the track state of their last answer, indexed by
  // core::TrackState. Takes the manager's lock: never call it while holding a
  // session's lock (the manager's is taken first).
  std::array<int, 3> sessions_by_track_state() const;
  const Options& options() const { return options_; }

 private:
  // OK when `owner` may create one more session; the caller holds mu_.
  absl::Status RoomFor(const std::string& owner) const;
  // With a frame budget: starts a new session's cap at the mean cap of the
  // budgeted sessions (mu_ held).
  void StartWhereTheOthersAre(SessionEntry* entry) const;
  // Makes session `id` live from its snapshot's bytes.
  absl::Status RestoreSnapshot(const std::string& id, const std::string& bytes);
  // Restores session `id` from the store when it is not live and has a
  // snapshot (a hand-over from another replica); true if it did.
  bool RestoreOnUse(const std::string& id);
  // Restores `id` from the store; true if the session is live afterwards.
  bool RestoreFromStore(const std::string& id);
  // The snapshot of `id` as a reader must see it: the writer's pending one
  // first, then the store's.
  absl::StatusOr<std::string> ReadSnapshot(const std::string& id) const;
  // Logs, counts and sets aside a snapshot that must not be trusted.
  void Refuse(const std::string& id, const absl::Status& why) const;
  // A closed or reaped session must not come back at the next start.
  void ForgetSnapshot(const std::string& id) const;
  // The entry's snapshot as the writer will encode it; the caller holds
  // entry->mu. Copies the tracker's state (tens of kB), not the request.
  SnapshotWriter::Encoder CaptureSnapshot(
      const std::shared_ptr<SessionEntry>& entry) const;
  // Validates a request and makes its tracker (decoding the background);
  // the algorithm it asked for goes to `algorithm` when not null.
  absl::StatusOr<std::unique_ptr<core::TrackingSession>> BuildTracker(
      const v1::CreateSessionRequest& request,
      core::Algorithm* algorithm) const;
  // The session named `id`, removed from the map when `remove`.
  absl::StatusOr<std::shared_ptr<SessionEntry>> Take(const std::string& id,
                                                     const std::string& owner,
                                                     bool remove);

  Options options_;
  std::map<std::string, core::MotionModel> models_;
  std::map<std::string, uint32_t> model_crc_;  // ModelFingerprint by name
  ServerMetrics* const metrics_;
  // The writer goes first: its thread uses the store.
  std::unique_ptr<SnapshotStore> store_;
  std::unique_ptr<SnapshotWriter> writer_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<SessionEntry>> sessions_;
  uint64_t next_id_ = 1;
};

// Fills a Session message from an entry (takes the entry's lock).
void DescribeSession(SessionEntry& entry, v1::Session* out);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SESSION_MANAGER_H_
