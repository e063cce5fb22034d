#ifndef POSESTREAM_SERVER_TRACKER_SERVER_H_
#define POSESTREAM_SERVER_TRACKER_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "server/identity_rate_quota.h"
#include "server/pose_tracker_service.h"
#include "server/session_manager.h"
#include "server/token_authenticator.h"
#include "server/worker_pool.h"

namespace posestream::server {

// Loads every `*.model` in a directory; a model's name is its file name without
// `.model`. A damaged model file fails the whole load with its path.
absl::StatusOr<std::map<std::string, core::MotionModel>> LoadModelDirectory(
    const std::string& dir);

// posestream-server without its flags: the gRPC server, health and reflection,
// the session reaper and graceful shutdown.
class TrackerServer {
 public:
  struct Options {
    std::string address = "0.0.0.0:50051";  // port 0 picks a free one
    SessionManager::Options sessions;
    int workers = 0;                  // 0: one per core
    // Sessions are created one at a time on a thread of their own, never on
    // gRPC's threads (a creation there held up other streams' frames by up to
    // 77 ms). A nice value above 0 (up to 19) also yields the cores to frames;
    // at 4 x 60 frames/s it measured no better than 0. kCreateNiceAuto: 19
    // with a frame budget (sessions.budget), whose operator has put the
    // running sessions' latency first (12 x 60 frames/s: every p99 of 16 runs
    // within 30 ms, against 14 of 16 at 0), else 0.
    static constexpr int kCreateNiceAuto = -1;
    int create_nice = kCreateNiceAuto;
    // The nice value (1..19) of the threads that track the frames of an
    // identity using more than its part of the workers (workers / identities
    // active), so that the kernel serves the identities within their part
    // first even against a frame already running (WorkerPool). 0: every
    // identity's frames on the same threads, shared out by use only.
    int over_share_nice = 19;
    // CreateSession calls waiting or running at once; more are refused.
    int max_pending_creates = 8;
    // Frames per second per identity (with authentication).
    IdentityRateQuota::Options frame_quota;
    // CreateSession calls per second per identity (with authentication): a
    // creation costs ~150 ms of the one creation thread, so without it one
    // identity churning sessions keeps every other identity's creations
    // waiting. The burst lets a client start its --max_sessions_per_identity
    // (8) sessions at once.
    IdentityRateQuota::Options create_quota{.per_second = 2, .burst = 8};
    // An identity over a quota is slowed down, not only refused: a refused
    // CreateSession is answered this long after it came, and a stream whose
    // frame was refused reads its next frame after a pause that starts at one
    // frame interval of the quota and doubles with each refusal in a row, up
    // to this (PoseTrackerService). A client that retries at once then sends
    // one request per pause, and flow control holds back the rest: in the
    // hostile soak two churners' refused requests were about 420 MB/s on
    // loopback. Each waiting call holds its request (kMaxPausedRefusals per
    // identity). 0: refusals are answered and streams read on at once. 100
    // ms by default: in 10-minute hostile soaks the well-behaved sessions
    // kept every answer with p99 37-44 ms, against 54 ms with 0; with 1000 ms
    // they met their own quota catching up after stalls and lost 3,359 of
    // 144,000 answers (docs/RELIABILITY.md, sessions 12 and 21).
    std::chrono::milliseconds quota_pause{100};
    int max_message_bytes = 8 << 20;  // gRPC receive limit per message
    // Each Track stream's HTTP/2 receive window (KiB): what a client may send
    // ahead of what the service has read. gRPC's BDP probing otherwise grows it
    // to the link's bandwidth-delay product with no bound the service sets: on
    // loopback one stream of maximum-size frames held ~80 MB. A fixed window
    // turns probing off; it bounds a stream to the window, the message being
    // received and the service's 3 frames. 0: gRPC's BDP probing (unbounded).
    // 1 MiB keeps 10 MB/s per stream on a 100 ms round trip.
    int http2_stream_window_kb = 1024;
    std::chrono::milliseconds reap_interval{5000};
    // Keepalive enforcement: pings more often than this without data count as
    // abuse.
    std::chrono::milliseconds min_ping_interval{10000};
    // Prometheus text on http://metrics_address/metrics; empty serves none.
    std::string metrics_address;
    // TLS: PEM certificate chain and private key; both empty serves plaintext.
    std::string tls_cert_file, tls_key_file;
    // PEM CA bundle: when set, clients must present a certificate it signed.
    std::string tls_client_ca_file;
    // Bearer tokens (TokenAuthenticator's format); empty lets every caller in
    // as the anonymous identity.
    std::string auth_token_file;
    absl::Status Validate() const;
  };

  static absl::StatusOr<std::unique_ptr<TrackerServer>> Start(
      const Options& options, std::map<std::string, core::MotionModel> models);
  ~TrackerServer();

  int port() const { return port_; }
  // Health turns NOT_SERVING, new streams and sessions get UNAVAILABLE, open
  // streams answer their frame in flight and end with UNAVAILABLE. The server
  // still answers health checks and unary calls, so that probes and balancers
  // see the change.
  void BeginDrain();
  // BeginDrain, then stop; calls still running after `grace` are cancelled.
  void Shutdown(std::chrono::milliseconds grace);
  void Wait() { server_->Wait(); }
  SessionManager& sessions() { return *sessions_; }
  ServerMetrics& metrics() { return *metrics_; }
  int metrics_port() const { return metrics_->port(); }
  // CreateSession calls waiting or running now.
  int pending_creates() const { return service_->pending_creates(); }
  // The creation thread's nice value, Options::create_nice resolved.
  int creation_nice() const { return creation_nice_; }

 private:
  TrackerServer() = default;
  void ReapLoop(std::chrono::milliseconds interval);

  bool snapshots_ = false;  // sessions have a snapshot store
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<TokenAuthenticator> authenticator_;
  std::unique_ptr<IdentityRateQuota> frame_quota_;
  std::unique_ptr<IdentityRateQuota> create_quota_;
  std::unique_ptr<SessionManager> sessions_;
  std::unique_ptr<WorkerPool> workers_;
  std::unique_ptr<WorkerPool> creators_;
  int creation_nice_ = 0;
  std::unique_ptr<PoseTrackerService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool shut_down_ = false;
  bool drained_ = false;
  std::thread reaper_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_TRACKER_SERVER_H_
