#ifndef POSESTREAM_CORE_FORMATS_POSE_CSV_H_
#define POSESTREAM_CORE_FORMATS_POSE_CSV_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/geometry/skeleton.h"

namespace posestream::core {

// A sequence of poses keyed by video frame index (DESIGN §3): rows only where
// the pose is known; a jump in `frames` is a gap. Joints are world mm.
struct PoseSequence {
  std::vector<int64_t> frames;  // strictly increasing, >= 0
  std::vector<Joints> poses;    // poses[i] belongs to frames[i]

  std::size_t size() const { return frames.size(); }
  // The pose of a frame, or nullptr when the frame has no row.
  const Joints* Find(int64_t frame) const;
  void Append(int64_t frame, const Joints& joints);
};

struct PoseCsvOptions {
  // A pose file larger than this is refused before it is read.
  std::size_t max_bytes = 512u << 20;
};

// The header line `frame,pelvis_x,pelvis_y,pelvis_z,...,head_z`.
std::string PoseCsvHeader();
absl::StatusOr<PoseSequence> ParsePoseCsv(const std::string& text);
absl::StatusOr<PoseSequence> ReadPoseCsv(const std::string& path,
                                         const PoseCsvOptions& options = {});
// Numbers are written in their shortest form that reads back bit-exactly.
std::string FormatPoseCsv(const PoseSequence& poses);
absl::Status WritePoseCsv(const std::string& path, const PoseSequence& poses);

// 2D joints (px), one column per joint, for `posestream project`.
using Joints2d = Eigen::Matrix<double, 2, kNumJoints>;
// `frame,pelvis_u,pelvis_v,...,head_u,head_v`; a joint behind the camera is
// written as empty fields.
std::string FormatProjectionCsv(
    const std::vector<int64_t>& frames, const std::vector<Joints2d>& joints,
    const std::vector<std::array<bool, kNumJoints>>& valid);

// Shortest decimal that parses back to the same double.
std::string FormatDouble(double v);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_POSE_CSV_H_
