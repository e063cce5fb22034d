#include "server/server_metrics.h"

#include <prometheus/text_serializer.h>

#include "absl/strings/str_cat.h"

namespace posestream::server {
namespace {

const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  // 0.1 ms .. 1 s: a 60 Hz frame has 16.7 ms.
  static const prometheus::Histogram::BucketBoundaries b = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.0075, 0.01, 0.0125,
      0.015,  0.02,    0.025,  0.05,  0.1,    0.25,  0.5,    1.0};
  return b;
}

}  // namespace

ServerMetrics::ServerMetrics()
    : registry_(std::make_shared<prometheus::Registry>()) {
  frames_ = &prometheus::BuildCounter()
                 .Name("posestream_frames_total")
                 .Help("Frames tracked")
                 .Register(*registry_)
                 .Add({});
  errors_ = &prometheus::BuildCounter()
                 .Name("posestream_frame_errors_total")
                 .Help("Frames refused, by reason (gRPC status code)")
                 .Register(*registry_);
  unauthenticated_ = &prometheus::BuildCounter()
                          .Name("posestream_unauthenticated_calls_total")
                          .Help("Calls refused for a missing or unknown token")
                          .Register(*registry_)
                          .Add({});
  sessions_ = &prometheus::BuildGauge()
                   .Name("posestream_active_sessions")
                   .Help("Sessions held")
                   .Register(*registry_)
                   .Add({});
  streams_ = &prometheus::BuildGauge()
                  .Name("posestream_open_streams")
                  .Help("Track streams open")
                  .Register(*registry_)
                  .Add({});
  evaluated_ = &prometheus::BuildCounter()
                    .Name("posestream_particles_evaluated_total")
                    .Help("Bottom-layer likelihood evaluations")
                    .Register(*registry_)
                    .Add({});
  pruned_ = &prometheus::BuildCounter()
                 .Name("posestream_particles_pruned_total")
                 .Help("Particles rejected by the image criteria")
                 .Register(*registry_)
                 .Add({});
  reseeded_ = &prometheus::BuildCounter()
                   .Name("posestream_particles_reseeded_total")
                   .Help("Particles replaced by silhouette hypotheses while "
                         "a track was lost")
                   .Register(*registry_)
                   .Add({});
  reacquisitions_ = &prometheus::BuildCounter()
                         .Name("posestream_reacquisitions_total")
                         .Help("Lost tracks found again (REACQUIRING -> "
                               "TRACKING)")
                         .Register(*registry_)
                         .Add({});
  frames_by_state_ = &prometheus::BuildCounter()
                          .Name("posestream_frames_by_track_state_total")
                          .Help("Frames answered, by the answer's track state")
                          .Register(*registry_);
  auto& by_state = prometheus::BuildGauge()
                       .Name("posestream_sessions_by_track_state")
                       .Help("Sessions by the track state of their last answer")
                       .Register(*registry_);
  for (const core::TrackState state :
       {core::TrackState::kTracking, core::TrackState::kLost,
        core::TrackState::kReacquiring}) {
    sessions_by_state_[static_cast<int>(state)] =
        &by_state.Add({{"state", core::TrackStateName(state)}});
  }
  auto& latency = prometheus::BuildHistogram()
                      .Name("posestream_stage_latency_seconds")
                      .Help("Time per frame in each stage")
                      .Register(*registry_);
  decode_ = &latency.Add({{"stage", "decode"}}, LatencyBuckets());
  evidence_ = &latency.Add({{"stage", "evidence"}}, LatencyBuckets());
  filter_ = &latency.Add({{"stage", "filter"}}, LatencyBuckets());
  total_ = &latency.Add({{"stage", "total"}}, LatencyBuckets());
}

absl::StatusOr<std::unique_ptr<ServerMetrics>> ServerMetrics::Create(
    const std::string& bind) {
  std::unique_ptr<ServerMetrics> m(new ServerMetrics);
  if (!bind.empty()) {
    try {
      m->exposer_ = std::make_unique<prometheus::Exposer>(bind);
      m->exposer_->RegisterCollectable(m->registry_);
    } catch (const std::exception& e) {
      return absl::UnavailableError(
          absl::StrCat("metrics: cannot serve on ", bind, ": ", e.what()));
    }
  }
  return m;
}

void ServerMetrics::RecordFrame(const core::FrameResult& r) {
  frames_->Increment();
  evaluated_->Increment(r.estimate.particles_evaluated);
  pruned_->Increment(r.estimate.particles_pruned);
  reseeded_->Increment(r.estimate.particles_reseeded);
  if (r.quality.reacquired) reacquisitions_->Increment();
  frames_by_state_->Add({{"state", core::TrackStateName(r.quality.state)}})
      .Increment();
  decode_->Observe(1e-6 * r.decode_us);
  evidence_->Observe(1e-6 * r.evidence_us);
  filter_->Observe(1e-6 * r.filter_us);
  total_->Observe(1e-6 * r.total_us);
}

void ServerMetrics::RecordFrameError(const std::string& reason) {
  errors_->Add({{"reason", reason}}).Increment();
}
void ServerMetrics::RecordUnauthenticated() { unauthenticated_->Increment(); }
void ServerMetrics::SetActiveSessions(int n) { sessions_->Set(n); }
void ServerMetrics::SetSessionsByTrackState(const std::array<int, 3>& count) {
  for (int i = 0; i < 3; ++i) sessions_by_state_[i]->Set(count[i]);
}
void ServerMetrics::SetOpenStreams(int n) { streams_->Set(n); }

int ServerMetrics::port() const {
  if (!exposer_) return 0;
  const std::vector<int> ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

std::string ServerMetrics::Text() const {
  return prometheus::TextSerializer().Serialize(registry_->Collect());
}

}  // namespace posestream::server
