#ifndef POSESTREAM_CLIENT_REPLAY_COMMAND_H_
#define POSESTREAM_CLIENT_REPLAY_COMMAND_H_

#include <algorithm>
#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "client/connection.h"
#include "posestream/v1/tracker.pb.h"

namespace posestream::client {

// What a replay or load run streams and how.
struct ReplaySource {
  std::string server = "localhost:50051";
  ClientSecurity security;
  std::string dataset;
  std::string subject = "S1";
  std::string action = "Walking";
  int trial = 1;
  std::string camera = "C1";
  std::string model;          // a name from ListMotionModels
  v1::TrackerConfig tracker;  // algorithm, particles, seed
  double rate_fps = 0;        // 0: as fast as the server answers
  int64_t first_frame = 0, last_frame = -1;
  std::string
      init;  // auto|ground_truth; empty: auto
  // Frames in flight; with tracker.smoothing_lag K, at least K + 1 are kept
  // in flight (StreamWindow), as the server answers frame t after frame t + K.
  int window = 4;
  int background_frames = 60;
};

// The frames a stream of `source` keeps in flight.
inline int StreamWindow(const ReplaySource& source) {
  return std::max(source.window, source.tracker.smoothing_lag() + 1);
}

struct ReplayOptions {
  ReplaySource source;
  std::string out;  // poses.csv, per_frame.csv, metrics.json, report.html
  bool progress = true;
};

// `posestream replay`: one session through the server, measured against the
// ground truth.
absl::Status RunReplay(const ReplayOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_REPLAY_COMMAND_H_
