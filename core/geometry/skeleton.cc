#include "core/geometry/skeleton.h"

namespace posestream::core {

std::optional<int> JointIndex(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (kJointNames[j] == name) return j;
  }
  return std::nullopt;
}

}  // namespace posestream::core
