#ifndef POSESTREAM_CORE_FORMATS_ACCLAIM_MOCAP_H_
#define POSESTREAM_CORE_FORMATS_ACCLAIM_MOCAP_H_

// Acclaim motion capture: the ASF skeleton and AMC motion files in which the
// CMU Graphics Lab Motion Capture Database is published. The generator uses a
// real CMU walk as a test motion that no procedural model made.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace posestream::core {

// One degree of freedom of a bone, in the order its values appear in an AMC
// line.
enum class AcclaimDof { kRx, kRy, kRz, kTx, kTy, kTz };

// One bone of an ASF skeleton. Directions and axes are in the ASF's own frame
// (for CMU: Y up), at rest.
struct AsfBone {
  std::string name;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitY();  // unit, ASF frame
  double length = 0;  // ASF length units (see AsfSkeleton::mm_per_unit)
  // C: the bone's local frame -> ASF frame, from the `axis` angles and order.
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
  std::string axis_order = "XYZ";  // order the rotations are applied in
  std::vector<AcclaimDof> dofs;    // order of this bone's values in AMC lines
  int parent = -1;                 // index into AsfSkeleton::bones; -1: root
};

struct AsfSkeleton {
  // mm per ASF length unit: the ASF `:units length L` says one unit is 1/L
  // inch (CMU: L = 0.45), so 25.4 / L.
  double mm_per_unit = 25.4;
  bool degrees = true;                  // angle unit of axes and AMC values
  std::vector<AcclaimDof> root_order;   // the root's AMC value order
  std::string root_axis_order = "XYZ";  // rotation order of the root
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // ASF units
  Eigen::Matrix3d root_orientation = Eigen::Matrix3d::Identity();
  std::vector<AsfBone> bones;  // parents come before their children

  std::optional<int> BoneIndex(absl::string_view name) const;
};

// The values of one AMC frame: [0] the root's (in root_order), then one vector
// per bone (index b + 1 for bones[b], in that bone's dof order), in the file's
// units (ASF length units, degrees or radians). A bone absent from the frame
// has zeros.
struct AmcFrame {
  int number = 0;  // the frame number written in the file
  std::vector<std::vector<double>> values;
};

struct AmcMotion {
  std::vector<AmcFrame> frames;
};

// Limits on what a file may make us hold; the defaults are far above any CMU
// file (35.asf: 30 bones, 35_01.amc: 358 frames).
struct AcclaimReadOptions {
  std::size_t max_bytes = 256u << 20;
  int max_bones = 512;
  int max_frames = 2000000;
  absl::Status Validate() const;
};

// Parses an ASF skeleton. `name` (usually the path) prefixes every error,
// which names the line: "35.asf:52: bone 'ltibia': length is not a number".
absl::StatusOr<AsfSkeleton> ParseAsf(absl::string_view text,
                                     const std::string& name,
                                     const AcclaimReadOptions& options = {});
absl::StatusOr<AsfSkeleton> ReadAsfFile(const std::string& path,
                                        const AcclaimReadOptions& options = {});

// Parses AMC frames for `skeleton`: every line names a bone of the skeleton
// and carries exactly its number of dofs; frame numbers increase.
absl::StatusOr<AmcMotion> ParseAmc(absl::string_view text,
                                   const std::string& name,
                                   const AsfSkeleton& skeleton,
                                   const AcclaimReadOptions& options = {});
absl::StatusOr<AmcMotion> ReadAmcFile(const std::string& path,
                                      const AsfSkeleton& skeleton,
                                      const AcclaimReadOptions& options = {});

// World positions of one frame, in mm and in the ASF's frame (for CMU: Y up,
// not yet our world frame): the root, and the far end of every bone.
struct AcclaimPose {
  Eigen::Vector3d root = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> bone_end;       // per AsfSkeleton::bones
  std::vector<Eigen::Matrix3d> bone_rotation;  // from rest, ASF frame
};

// Forward kinematics: each bone turns by C M C^-1 about its parent's end (M
// the frame's rotation in the bone's axis order), and its end lies
// `length` along its rest direction so turned.
AcclaimPose ForwardKinematics(const AsfSkeleton& skeleton,
                              const AmcFrame& frame);
// The rest pose (every AMC value zero).
AcclaimPose RestPose(const AsfSkeleton& skeleton);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_ACCLAIM_MOCAP_H_
