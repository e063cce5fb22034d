#ifndef POSESTREAM_SERVER_SESSION_MANAGER_H_
#define POSESTREAM_SERVER_SESSION_MANAGER_H_

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/motion_model.h"
#include "core/tracking_session.h"
#include "posestream/v1/tracker.pb.h"

namespace posestream::server {

// One client session: its tracker and counters. `mu` guards the tracker; one
// stream at a time holds `streaming`.
struct SessionEntry {
  std::string id;
  std::string request_fingerprint;  // the CreateSessionRequest, for idempotency
  std::string owner;  // identity of the creator ("" without authentication)
  core::Algorithm algorithm = core::Algorithm::kIcpf;
  std::mutex mu;
  std::unique_ptr<core::TrackingSession> tracker;
  bool streaming = false;
  std::chrono::steady_clock::time_point last_used;
};

class SessionManager {
 public:
  struct Options {
    int max_sessions = 16;
    std::chrono::milliseconds session_ttl{300000};
    int max_background_frames = 120;
    int max_particles = 5000;
    // Threads one session's filter may use (0: as many as the server has
    // workers); the service lends them to a session only while fewer
    // sessions are busy than there are workers.
    int session_threads = 1;
    core::JpegDecoder::Options jpeg;
    absl::Status Validate() const;
  };

  // `models` by name (file name without .model).
  SessionManager(const Options& options,
                 std::map<std::string, core::MotionModel> models);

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
  // Claims the session for a stream; FAILED_PRECONDITION when another stream
  // has it.
  absl::StatusOr<std::shared_ptr<SessionEntry>> AcquireStream(
      const std::string& id, const std::string& owner = "");
  void ReleaseStream(const std::shared_ptr<SessionEntry>& entry);
  // Drops sessions idle (and not streaming) for longer than the TTL; returns
  // how many.
  int ReapIdle(std::chrono::steady_clock::time_point now);

  std::vector<std::string> ModelNames() const;
  int active_sessions() const;
  const Options& options() const { return options_; }

 private:
  // The session named `id`, removed from the map when `remove`.
  absl::StatusOr<std::shared_ptr<SessionEntry>> Take(const std::string& id,
                                                     const std::string& owner,
                                                     bool remove);

  Options options_;
  std::map<std::string, core::MotionModel> models_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<SessionEntry>> sessions_;
  uint64_t next_id_ = 1;
};

// Fills a Session message from an entry (takes the entry's lock).
void DescribeSession(SessionEntry& entry, v1::Session* out);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SESSION_MANAGER_H_
