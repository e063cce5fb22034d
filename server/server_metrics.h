#ifndef POSESTREAM_SERVER_SERVER_METRICS_H_
#define POSESTREAM_SERVER_SERVER_METRICS_H_

#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <array>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/tracking/tracking_session.h"

namespace posestream::server {

// Prometheus metrics of the service, served as text on /metrics when a port is
// given. Latencies are in seconds, as Prometheus expects.
class ServerMetrics {
 public:
  // `bind` like "0.0.0.0:9100"; empty serves nothing (the metrics are still
  // counted).
  static absl::StatusOr<std::unique_ptr<ServerMetrics>> Create(
      const std::string& bind);

  void RecordFrame(const core::FrameResult& result);
  // `reason` is the gRPC status code's name, e.g. INVALID_ARGUMENT.
  void RecordFrameError(const std::string& reason);
  void RecordUnauthenticated();
  void SetActiveSessions(int n);
  // Sessions by the track state of their last answer (core::TrackState
  // order: tracking, lost, reacquiring).
  void SetSessionsByTrackState(const std::array<int, 3>& count);
  void SetOpenStreams(int n);
  // The port /metrics is served on, or 0.
  int port() const;
  // The text exposition, for tests and logs.
  std::string Text() const;

 private:
  ServerMetrics();
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Counter* frames_;
  prometheus::Family<prometheus::Counter>* errors_;
  prometheus::Counter* unauthenticated_;
  prometheus::Gauge* sessions_;
  prometheus::Gauge* streams_;
  prometheus::Counter* evaluated_;
  prometheus::Counter* pruned_;
  prometheus::Counter* reseeded_;
  prometheus::Counter* reacquisitions_;
  prometheus::Family<prometheus::Counter>* frames_by_state_;
  std::array<prometheus::Gauge*, 3> sessions_by_state_{};
  prometheus::Histogram* decode_;
  prometheus::Histogram* evidence_;
  prometheus::Histogram* filter_;
  prometheus::Histogram* total_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SERVER_METRICS_H_
