#ifndef POSESTREAM_SERVER_POSE_TRACKER_SERVICE_H_
#define POSESTREAM_SERVER_POSE_TRACKER_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "posestream/v1/tracker.grpc.pb.h"
#include "server/delayed_calls.h"
#include "server/identity_rate_quota.h"
#include "server/server_metrics.h"
#include "server/session_manager.h"
#include "server/token_authenticator.h"
#include "server/worker_pool.h"

namespace posestream::server {

class TrackReactor;

// DESIGN §6 on gRPC's callback API. Frames are processed on a bounded worker
// pool; each stream has a few frames in flight at most (TrackReactor), so no
// client can make the server queue frames. A session has one stream at a
// time; a newer stream of its owner takes over (the older ends ABORTED).
// Sessions are created on their own pool (`creators`, normally one thread):
// learning a background takes tens of milliseconds, which on gRPC's threads
// held up the frames of running sessions.
class PoseTrackerService final : public v1::PoseTracker::CallbackService {
 public:
  // `authenticator` (may be null: every caller is the anonymous identity "")
  // checks the bearer token of every call. At most `max_pending_creates`
  // CreateSession calls wait or run at once; more are refused with
  // RESOURCE_EXHAUSTED. `frame_quota` (may be null: none) bounds each
  // identity's frames per second; frames over it are refused. `create_quota`
  // (may be null: none) bounds each identity's CreateSession calls per
  // second; calls over it are refused with RESOURCE_EXHAUSTED before they
  // queue for the creation thread. `quota_pause` (0: none) slows down an
  // identity over a quota: its refused CreateSession calls are answered that
  // long after they came (at most kMaxPausedRefusals per identity at a time;
  // more are answered at once), and a stream whose frame was refused reads
  // its next one after a pause that starts at one frame interval of the quota
  // and doubles with every refusal in a row, up to `quota_pause`.
  PoseTrackerService(SessionManager* sessions, WorkerPool* workers,
                     WorkerPool* creators, int max_pending_creates,
                     ServerMetrics* metrics,
                     const TokenAuthenticator* authenticator = nullptr,
                     IdentityRateQuota* frame_quota = nullptr,
                     IdentityRateQuota* create_quota = nullptr,
                     std::chrono::milliseconds quota_pause = {});
  ~PoseTrackerService() override;

  grpc::ServerUnaryReactor* CreateSession(
      grpc::CallbackServerContext* ctx, const v1::CreateSessionRequest* request,
      v1::Session* response) override;
  grpc::ServerBidiReactor<v1::Frame, v1::PoseEstimate>* Track(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* GetSession(grpc::CallbackServerContext* ctx,
                                       const v1::GetSessionRequest* request,
                                       v1::Session* response) override;
  grpc::ServerUnaryReactor* CloseSession(grpc::CallbackServerContext* ctx,
                                         const v1::CloseSessionRequest* request,
                                         v1::Session* response) override;
  grpc::ServerUnaryReactor* ListMotionModels(
      grpc::CallbackServerContext* ctx,
      const v1::ListMotionModelsRequest* request,
      v1::ListMotionModelsResponse* response) override;

  // Stops taking work: new streams get UNAVAILABLE, open streams finish their
  // frame in flight and end with UNAVAILABLE.
  void BeginDrain();
  bool draining() const { return draining_; }
  int open_streams() const;
  int pending_creates() const { return pending_creates_; }
  // Every paused refusal and paused stream read has run (after BeginDrain,
  // they run at once).
  bool delayed_calls_done() const { return delayed_.idle(); }

  // Refused CreateSession calls of one identity that may wait out their pause
  // at once: each holds its request (up to --max_message_bytes) until it is
  // answered.
  static constexpr int kMaxPausedRefusals = 2;

 private:
  friend class TrackReactor;
  void Register(TrackReactor* r);
  void Unregister(TrackReactor* r);

  // The caller's identity, or UNAUTHENTICATED.
  absl::StatusOr<std::string> Identify(
      const grpc::CallbackServerContext* ctx) const;

  // Takes one frame of `identity`'s quota; false when it is over it.
  bool AdmitFrame(const std::string& identity);
  // How long a stream waits before its next read after `streak` frames in a
  // row were refused by the quota (0: at once).
  std::chrono::milliseconds ReadPauseAfter(int streak) const;

  // Answers a CreateSession refused by the quota, after the pause when
  // `identity` has a place for one more paused refusal, else at once.
  grpc::ServerUnaryReactor* RefuseCreation(grpc::CallbackServerContext* ctx,
                                           const std::string& identity,
                                           const grpc::Status& status);

  // The body of CreateSession, run on the creators' pool.
  grpc::Status CreateNow(const v1::CreateSessionRequest& request,
                         const std::string& owner, v1::Session* response);

  SessionManager* sessions_;
  WorkerPool* workers_;
  WorkerPool* creators_;
  const int max_pending_creates_;
  std::atomic<int> pending_creates_{0};
  ServerMetrics* metrics_;
  const TokenAuthenticator* authenticator_;
  IdentityRateQuota* frame_quota_;
  IdentityRateQuota* create_quota_;
  std::atomic<bool> draining_{false};
  std::atomic<int> frames_in_work_{0};  // frames being processed now
  const std::chrono::milliseconds quota_pause_;
  mutable std::mutex mu_;
  std::set<TrackReactor*> streams_;
  std::map<std::string, int> paused_refusals_;  // by identity, under mu_
  // Last, so that it runs what waits before anything it calls into goes.
  DelayedCalls delayed_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_POSE_TRACKER_SERVICE_H_
