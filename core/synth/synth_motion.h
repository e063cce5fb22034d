#ifndef POSESTREAM_CORE_SYNTH_SYNTH_MOTION_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_MOTION_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry/skeleton.h"

namespace posestream::core {

// Body proportions of the synthetic subject (mm). Shared by every trial of a
// subject, as a real subject's are.
struct SynthBody {
  double height = 1750;  // floor to top of head
  double hip_half_width = 95, hip_drop = 20;
  double thigh = 440, shank = 430, ankle_height = 75;
  double foot_forward = 175, foot_back = 55;  // toe and heel from the ankle
  double spine = 480, shoulder_half_width = 175, shoulder_drop = 40;
  double upper_arm = 290, forearm = 265, hand = 85;
  double neck_to_head = 200;  // thorax to the head joint (centre of the head)

  // Proportions of a 1750 mm adult scaled to `height_mm`.
  static SynthBody ForHeight(double height_mm);
};

// Where the walker goes (world frame, seen from above).
enum class WalkPath {
  // Counter-clockwise round an ellipse centred on the world origin: the
  // standard dataset's walk.
  kEllipse,
  // Steering from waypoint to waypoint with a limited turn rate and a random
  // wander of the heading: the hard suite's path, which never repeats.
  kWander,
};

// A walk in world mm at `fps` frames per second. The defaults are the
// standard dataset's walk; the kWander fields and `step_variation` are off
// (and draw no random numbers) unless set, so that standard datasets stay
// byte-identical.
struct WalkOptions {
  uint64_t seed = 1;
  int frames = 600;
  double fps = 60;
  double speed = 1350;          // mean walking speed, mm/s
  double ellipse_a = 1400;      // semi-axis along world x, mm
  double ellipse_b = 900;       // semi-axis along world y, mm
  double start_angle = 0;       // where on the ellipse the walk starts, rad
  double stride_length = 1450;  // mean length of a full gait cycle, mm
  // Cycle-to-cycle variation (relative spread of amplitudes, speed and stride).
  double variation = 0.08;

  WalkPath path = WalkPath::kEllipse;
  // kWander: the waypoints to visit in order (world mm); after the last, more
  // are drawn from the seed inside the ellipse_a x ellipse_b ellipse. Empty:
  // all drawn.
  std::vector<Eigen::Vector2d> waypoints;
  Eigen::Vector2d start_position = Eigen::Vector2d::Zero();  // kWander, mm
  double start_heading = 0;      // kWander, rad (0 = world +x)
  double min_turn_radius = 900;  // kWander: tightest turn, mm
  double heading_wander = 0;  // kWander: spread of the random turn rate, rad/s
  double waypoint_reach = 450;  // kWander: a waypoint counts as reached, mm
  // Relative spread of changes drawn per step (half gait cycle), on top of
  // `variation`: speed, stride, leg and (left and right apart) arm swing,
  // elbow bend, arm abduction, step width, trunk lean forward and sideways,
  // chest twist, shoulder shrug and head pitch. 0: none (the standard walk).
  double step_variation = 0;
  absl::Status Validate() const;
};

// One frame of the walk: the 15 HumanEva joints plus the extra points the
// picture needs (feet and hands), all world mm.
struct WalkFrame {
  Joints joints;
  std::array<Eigen::Vector3d, 2> toe, heel, hand;  // [0] left, [1] right
  Eigen::Matrix3d pelvis_rotation;  // pelvis segment frame -> world
  Eigen::Matrix3d chest_rotation;   // chest segment frame -> world
  double gait_phase = 0;            // rad, 0 at right heel strike
  double heading = 0;  // direction of travel, world rad (0 = world +x)
};

// A procedural walk: hip and knee flexion curves, counter-phase arm swing,
// pelvis rotation and list, bob from leg geometry (the lower foot touches the
// floor), sway, and smooth per-cycle variation of every amplitude.
absl::StatusOr<std::vector<WalkFrame>> GenerateWalk(const WalkOptions& options,
                                                    const SynthBody& body);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_MOTION_H_
