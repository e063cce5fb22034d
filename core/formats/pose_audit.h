#ifndef POSESTREAM_CORE_FORMATS_POSE_AUDIT_H_
#define POSESTREAM_CORE_FORMATS_POSE_AUDIT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/formats/pose_csv.h"

namespace posestream::core {

// Checks that a ground-truth pose is one a person can take. Real motion capture
// is corrupt in places at the source (HumanEva-I S3's walking has its head
// marker on the chest in most frames), and a model trained on such poses
// learns a person whose head is below the thorax.
struct PoseAuditOptions {
  // A bone (joint to its parent) may differ from the file's median length of
  // that bone by at most this fraction.
  double bone_tolerance = 0.25;
  // The head must be at least this far above the thorax, mm (world z).
  double head_above_thorax_mm = 50;
  // A joint may move at most this far between consecutive frames, mm (15 m/s
  // at HumanEva's 60 Hz: a walker's swinging foot peaks near 10 m/s in the
  // generated walks, a marker that jumps moves much further).
  double max_joint_step_mm = 250;
};

struct PoseFault {
  int64_t frame = 0;
  int joint = 0;     // HumanEva-15 index of the joint blamed
  std::string what;  // e.g. "head is 12 mm below the thorax"
};

struct PoseAudit {
  std::vector<PoseFault> faults;  // in frame order
  int frames_checked = 0;
  int frames_failing = 0;  // frames with at least one fault
  double share_failing() const {
    return frames_checked ? static_cast<double>(frames_failing) / frames_checked
                          : 0.0;
  }
};

PoseAudit AuditPoses(const PoseSequence& poses,
                     const PoseAuditOptions& options = {});

// Rebuilds every joint blamed by the audit from its parent, with the median
// offset (joint minus parent, in the body axes of BodyFrame) over the frames
// where that joint passed. A frame whose pelvis, hips or thorax are blamed has
// no trustworthy body axes and is left as it is, as is a joint that passed in
// no frame. Returns how many joints were rebuilt; `unrepaired` (optional)
// receives the faults left as they were.
int RepairPoses(PoseSequence* poses, const PoseAudit& audit,
                std::vector<PoseFault>* unrepaired = nullptr);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_POSE_AUDIT_H_
