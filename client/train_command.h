#ifndef POSESTREAM_CLIENT_TRAIN_COMMAND_H_
#define POSESTREAM_CLIENT_TRAIN_COMMAND_H_

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace posestream::client {

// `posestream train`: a motion model from pose CSVs and, with a dataset,
// criterion II's bounds from the training videos' real silhouettes.
struct TrainCommandOptions {
  std::vector<std::string> ground_truth;  // pose CSVs of one activity
  std::string dataset;                    // optional HumanEva-layout root
  std::string subject = "S1";
  std::string action = "Walking";
  int trial = 3;                     // the training trial's videos
  std::vector<std::string> cameras;  // e.g. C1,C2,C3
  std::string out;                   // FILE.model
  // Criterion II bounds: the [q, 1 - q] quantiles of the measured positions,
  // widened by margin.
  double bounds_quantile = 0.005;
  double bounds_margin = 0.02;
  int components = 0;  // PCA components (0: the 95 % variance rule)
  // Ground truth is audited (core/formats/pose_audit.h): a file in which more
  // than max_failing_share of the frames fail is refused, unless repair
  // rebuilds the failing joints.
  double max_failing_share = 0.01;
  bool repair = false;
};

absl::Status RunTrain(const TrainCommandOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_TRAIN_COMMAND_H_
