#ifndef POSESTREAM_CORE_GEOMETRY_SKELETON_H_
#define POSESTREAM_CORE_GEOMETRY_SKELETON_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

namespace posestream::core {

// The HumanEva-15 skeleton (DESIGN §3). This order is used in every file,
// message and measure of the project.
inline constexpr int kNumJoints = 15;

enum Joint : int {
  kPelvis = 0,
  kThorax = 1,
  kLShoulder = 2,
  kLElbow = 3,
  kLWrist = 4,
  kRShoulder = 5,
  kRElbow = 6,
  kRWrist = 7,
  kLHip = 8,
  kLKnee = 9,
  kLAnkle = 10,
  kRHip = 11,
  kRKnee = 12,
  kRAnkle = 13,
  kHead = 14,
};

// Parent of each joint; -1 for the root (pelvis).
inline constexpr std::array<int, kNumJoints> kJointParents = {
    -1, 0, 1, 2, 3, 1, 5, 6, 0, 8, 9, 0, 11, 12, 1};

inline constexpr std::array<const char*, kNumJoints> kJointNames = {
    "pelvis",    "thorax", "lshoulder", "lelbow", "lwrist",
    "rshoulder", "relbow", "rwrist",    "lhip",   "lknee",
    "lankle",    "rhip",   "rknee",     "rankle", "head"};

// 15 joint positions, one column per joint in HumanEva-15 order. The frame and
// unit are those of the owner (world mm unless stated otherwise).
using Joints = Eigen::Matrix<double, 3, kNumJoints>;

// Index of a joint by its HumanEva-15 name, or nullopt.
std::optional<int> JointIndex(std::string_view name);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_GEOMETRY_SKELETON_H_
