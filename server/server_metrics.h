#ifndef POSESTREAM_SERVER_SERVER_METRICS_H_
#define POSESTREAM_SERVER_SERVER_METRICS_H_

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <array>
#include <cstddef>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/tracking/tracking_session.h"

struct MHD_Daemon;

namespace posestream::server {

// Prometheus metrics of the service, served as text on /metrics when a port is
// given. Latencies are in seconds, memory in bytes, as Prometheus expects.
//
// /metrics is served by libmicrohttpd on one thread of its own with an 8 MiB
// stack, not by prometheus-cpp's Exposer: the Exposer's civetweb threads have
// a fixed 100 KiB stack (Debian's build), glibc carves each thread's static
// TLS out of its stack, and where liblapack.so.3 is OpenBLAS (60 KiB of TLS)
// a scrape overflowed what was left.
class ServerMetrics {
 public:
  // `bind` like "0.0.0.0:9100"; empty serves nothing (the metrics are still
  // counted).
  static absl::StatusOr<std::unique_ptr<ServerMetrics>> Create(
      const std::string& bind);
  ~ServerMetrics();

  void RecordFrame(const core::FrameResult& result);
  // `reason` is the gRPC status code's name, e.g. INVALID_ARGUMENT.
  void RecordFrameError(const std::string& reason);
  // A frame tracked under the frame budget's cap, `particles` below its
  // session's count.
  void RecordShedding(int particles);
  // A frame tracked on the over-share threads (its identity was using more
  // than its part of the workers, WorkerPool).
  void RecordOverShareFrame();
  void RecordUnauthenticated();
  // A call or frame refused by a limit, named by its flag (e.g.
  // "max_sessions_per_identity").
  void RecordLimitRefusal(const std::string& limit);
  // A Track stream taken over by a newer stream of its session.
  void RecordStreamSuperseded();
  void SetActiveSessions(int n);
  // Sessions by the track state of their last answer (core::TrackState
  // order: tracking, lost, reacquiring).
  void SetSessionsByTrackState(const std::array<int, 3>& count);
  void SetOpenStreams(int n);
  // Snapshots (snapshot_writer.h): the time a frame spent handing its
  // session's snapshot over, and the store's time to write one (s).
  void RecordSnapshotCaptured(double seconds);
  void RecordSnapshotWritten(double seconds, std::size_t bytes);
  // `op`: write, remove, read, or dropped (the write queue was full).
  void RecordSnapshotStoreError(const std::string& op);
  // A snapshot that failed to decode or no longer fits this server.
  void RecordSnapshotRefused();
  // A session resumed from a snapshot (a restart or a hand-over).
  void RecordSnapshotRestored();
  // The port /metrics is served on, or 0.
  int port() const;
  // The text exposition, for tests and logs; what a scrape gets. The process
  // memory gauge is read here, so it is as fresh as the scrape.
  std::string Text() const;

 private:
  struct DaemonStop {
    void operator()(MHD_Daemon* daemon) const;
  };

  ServerMetrics();
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Counter* frames_;
  prometheus::Family<prometheus::Counter>* errors_;
  prometheus::Counter* unauthenticated_;
  prometheus::Family<prometheus::Counter>* limit_refusals_;
  prometheus::Counter* superseded_;
  prometheus::Gauge* sessions_;
  prometheus::Gauge* streams_;
  prometheus::Counter* evaluated_;
  prometheus::Counter* pruned_;
  prometheus::Counter* reseeded_;
  prometheus::Counter* frames_shed_;
  prometheus::Counter* frames_over_share_;
  prometheus::Counter* particles_shed_;
  prometheus::Counter* reacquisitions_;
  prometheus::Family<prometheus::Counter>* frames_by_state_;
  std::array<prometheus::Gauge*, 3> sessions_by_state_{};
  prometheus::Histogram* decode_;
  prometheus::Histogram* evidence_;
  prometheus::Histogram* filter_;
  prometheus::Histogram* total_;
  prometheus::Gauge* resident_bytes_;
  prometheus::Histogram* snapshot_capture_;
  prometheus::Histogram* snapshot_write_;
  prometheus::Counter* snapshots_written_;
  prometheus::Counter* snapshot_bytes_written_;
  prometheus::Family<prometheus::Counter>* snapshot_store_errors_;
  prometheus::Counter* snapshots_refused_;
  prometheus::Counter* snapshots_restored_;
  int port_ = 0;
  // Last: stopped (its thread joined) before any metric it serves is freed.
  std::unique_ptr<MHD_Daemon, DaemonStop> daemon_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SERVER_METRICS_H_
