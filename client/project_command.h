#ifndef POSESTREAM_CLIENT_PROJECT_COMMAND_H_
#define POSESTREAM_CLIENT_PROJECT_COMMAND_H_

#include <string>

#include "absl/status/status.h"

namespace posestream::client {

// `posestream project`: projects every row of a pose CSV (world mm) through a
// .cal and writes `frame,pelvis_u,pelvis_v,...` (px) to out_csv.
absl::Status ProjectPoseFile(const std::string& calibration_path,
                             const std::string& joints_csv,
                             const std::string& out_csv);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_PROJECT_COMMAND_H_
