#include "client/project_command.h"

#include "core/formats/pose_csv.h"
#include "core/geometry/camera.h"
#include "core/support/text_file.h"

namespace posestream::client {

absl::Status ProjectPoseFile(const std::string& calibration_path,
                             const std::string& joints_csv,
                             const std::string& out_csv) {
  absl::StatusOr<core::Calibration> cal = core::ReadCalFile(calibration_path);
  if (!cal.ok()) return cal.status();
  absl::StatusOr<core::Camera> camera = core::Camera::Create(*cal);
  if (!camera.ok()) return camera.status();
  absl::StatusOr<core::PoseSequence> poses = core::ReadPoseCsv(joints_csv);
  if (!poses.ok()) return poses.status();
  std::vector<core::Joints2d> pixels(poses->size());
  std::vector<std::array<bool, core::kNumJoints>> valid(poses->size());
  for (std::size_t i = 0; i < poses->size(); ++i) {
    for (int j = 0; j < core::kNumJoints; ++j) {
      const auto px = camera->Project(poses->poses[i].col(j));
      valid[i][j] = px.has_value();
      pixels[i].col(j) = px.value_or(Eigen::Vector2d::Zero());
    }
  }
  return core::WriteTextFile(
      out_csv, core::FormatProjectionCsv(poses->frames, pixels, valid));
}

}  // namespace posestream::client
