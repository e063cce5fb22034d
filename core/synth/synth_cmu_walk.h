#ifndef POSESTREAM_CORE_SYNTH_SYNTH_CMU_WALK_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_CMU_WALK_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/synth/synth_motion.h"

namespace posestream::core {

// A real walk for the generator: CMU motion capture (ASF + AMC) mapped to the
// HumanEva-15 joints and our world frame, resampled to the dataset's rate.
//
// Joint mapping (CMU bone ends, "end(b)" = the far end of bone b):
//   lhip, rhip       end(lhipjoint), end(rhipjoint)
//   pelvis           midpoint of the two hips
//   thorax           end(thorax) (the base of the neck, where the clavicles
//                    start)
//   l/rshoulder      end(l/rclavicle)
//   l/relbow         end(l/rhumerus)
//   l/rwrist         end(l/rradius)
//   l/rknee          end(l/rfemur)
//   l/rankle         end(l/rtibia)
//   head             midpoint of end(upperneck) (skull base) and end(head)
//                    (top of the head): the centre of the head, as the
//                    generator's own head joint is
// and for the picture: toe end(l/rtoes), hand end(l/rhand), heel a point
// below and behind the ankle that turns with the foot.
// Frames: CMU is Y up in its own length unit; world = (x, -z, y) in mm, which
// keeps the frame right-handed with z up.
struct CmuWalkOptions {
  std::string asf_path, amc_path;
  double source_fps = 120;  // the AMC's rate (CMU: 120 Hz)
  double fps = 60;          // output rate; frames are interpolated linearly
  // Placement in world mm / rad: the middle of the path goes to `centre`, the
  // overall direction of travel to `heading`, and the lowest foot point of
  // the whole walk to z = 0.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double heading = 0;
  absl::Status Validate() const;
};

struct CmuWalk {
  std::vector<WalkFrame> frames;  // world mm, at options.fps
  // The subject's proportions from the skeleton's bone lengths (mm), for a
  // procedural walk of the same person. hip_drop is 0: the mapped pelvis is
  // the hips' midpoint.
  SynthBody body;
};

absl::StatusOr<CmuWalk> LoadCmuWalk(const CmuWalkOptions& options);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_CMU_WALK_H_
