#ifndef POSESTREAM_CLIENT_TRACK_COMMAND_H_
#define POSESTREAM_CLIENT_TRACK_COMMAND_H_

#include <string>

#include "absl/status/status.h"
#include "core/tracking/particle_filter.h"
#include "core/tracking/track_quality.h"

namespace posestream::client {

// `posestream track`: runs a tracker in-process over one video of a
// HumanEva-layout dataset and writes poses.csv, per_frame.csv and metrics.json
// into `out`.
struct TrackCommandOptions {
  std::string dataset;
  std::string subject = "S1";
  std::string action = "Walking";
  int trial = 1;
  std::string camera = "C1";
  std::string model;
  std::string constraints = "both";  // both|limb|joint|none (ICPF)
  std::string init = "auto";         // auto|ground_truth
  double reseed_fraction = 0.3;      // core::SessionConfig::reseed_fraction
  // SessionConfig::min_survivors_while_tracking
  double min_survivors_tracking = 0.5;
  int particles_while_tracking = 0;  // SessionConfig::particles_while_tracking
  core::TrackMonitor::Options monitor =
      core::TrackMonitor::Options::Verdict();  // SessionConfig::monitor
  int smoothing_lag = 0;  // frames; core::SessionConfig::smoothing_lag
  std::string smoothing_method = "ancestry";  // ancestry|backward
  bool smoothing_average = true;  // core::SessionConfig::smoothing_average
  std::string out;
  int max_frames = -1;  // all when < 0
  core::ParticleFilter::Options filter;
  core::EvidenceExtractor::Options evidence;
};

absl::Status RunTrack(const TrackCommandOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_TRACK_COMMAND_H_
