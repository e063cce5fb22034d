#include "core/formats/pose_audit.h"

#include <algorithm>
#include <array>
#include <map>
#include <optional>

#include "absl/strings/str_format.h"
#include "core/geometry/pose.h"

namespace posestream::core {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double BoneLength(const Joints& j, int joint) {
  return (j.col(joint) - j.col(kJointParents[joint])).norm();
}

// The joints whose faults leave a frame without trustworthy body axes.
bool DefinesBodyAxes(int joint) {
  return joint == kPelvis || joint == kThorax || joint == kLHip ||
         joint == kRHip;
}

}  // namespace

PoseAudit AuditPoses(const PoseSequence& poses,
                     const PoseAuditOptions& options) {
  PoseAudit audit;
  audit.frames_checked = static_cast<int>(poses.size());
  auto head_rise = [](const Joints& p) { return p(2, kHead) - p(2, kThorax); };
  // Median bone lengths; the head's only over the frames where it is above
  // the thorax, since a marker on the chest in most frames would make the
  // wrong length the median.
  std::array<double, kNumJoints> median_bone{};
  for (int j = 1; j < kNumJoints; ++j) {
    std::vector<double> lengths;
    lengths.reserve(poses.size());
    for (const Joints& p : poses.poses) {
      if (j == kHead && head_rise(p) < options.head_above_thorax_mm) continue;
      lengths.push_back(BoneLength(p, j));
    }
    median_bone[j] = Median(std::move(lengths));
  }
  // Where each joint last passed, for the step check.
  std::array<std::optional<std::size_t>, kNumJoints> last_sound;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Joints& p = poses.poses[i];
    const int64_t frame = poses.frames[i];
    std::array<bool, kNumJoints> blamed{};
    auto blame = [&](int joint, std::string what) {
      if (blamed[joint]) return;  // one fault per joint and frame
      blamed[joint] = true;
      audit.faults.push_back({frame, joint, std::move(what)});
    };
    const double rise = head_rise(p);
    if (rise < options.head_above_thorax_mm) {
      blame(kHead, absl::StrFormat("head is %.0f mm above the thorax (at "
                                   "least %.0f expected)",
                                   rise, options.head_above_thorax_mm));
    }
    for (int j = 1; j < kNumJoints; ++j) {
      const double length = BoneLength(p, j);
      if (median_bone[j] > 0 && std::abs(length - median_bone[j]) >
                                    options.bone_tolerance * median_bone[j]) {
        blame(j, absl::StrFormat("bone %s-%s is %.0f mm, the file's median "
                                 "%.0f mm",
                                 kJointNames[kJointParents[j]], kJointNames[j],
                                 length, median_bone[j]));
      }
    }
    for (int j = 0; j < kNumJoints; ++j) {
      if (blamed[j] || !last_sound[j]) continue;
      const std::size_t k = *last_sound[j];
      const int64_t gap = frame - poses.frames[k];
      const double step = (p.col(j) - poses.poses[k].col(j)).norm();
      if (step > options.max_joint_step_mm * gap) {
        blame(j, absl::StrFormat("%s moved %.0f mm in %d frame(s)",
                                 kJointNames[j], step, gap));
      }
    }
    bool any = false;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!blamed[j]) last_sound[j] = i;
      any = any || blamed[j];
    }
    audit.frames_failing += any;
  }
  return audit;
}

int RepairPoses(PoseSequence* poses, const PoseAudit& audit,
                std::vector<PoseFault>* unrepaired) {
  // Faults by row, and whether a row's body axes can be trusted.
  std::map<int64_t, std::size_t> row_of;
  for (std::size_t i = 0; i < poses->size(); ++i) row_of[poses->frames[i]] = i;
  std::vector<std::array<bool, kNumJoints>> blamed(poses->size());
  for (const PoseFault& f : audit.faults) {
    if (auto it = row_of.find(f.frame); it != row_of.end())
      blamed[it->second][f.joint] = true;
  }
  auto axes_trusted = [&](std::size_t i) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (blamed[i][j] && DefinesBodyAxes(j)) return false;
    }
    return true;
  };
  // The median offset of each joint from its parent, in body axes, over the
  // rows where the joint passed.
  std::array<std::array<std::vector<double>, 3>, kNumJoints> offsets;
  std::vector<std::optional<Eigen::Matrix3d>> axes(poses->size());
  for (std::size_t i = 0; i < poses->size(); ++i) {
    if (!axes_trusted(i)) continue;
    absl::StatusOr<Eigen::Matrix3d> r = BodyFrame(poses->poses[i]);
    if (!r.ok()) continue;
    axes[i] = *r;
    const Joints& p = poses->poses[i];
    for (int j = 1; j < kNumJoints; ++j) {
      if (blamed[i][j]) continue;
      const Eigen::Vector3d o =
          r->transpose() * (p.col(j) - p.col(kJointParents[j]));
      for (int c = 0; c < 3; ++c) offsets[j][c].push_back(o[c]);
    }
  }
  std::array<std::optional<Eigen::Vector3d>, kNumJoints> median_offset;
  for (int j = 1; j < kNumJoints; ++j) {
    if (offsets[j][0].empty()) continue;
    median_offset[j] = Eigen::Vector3d(
        Median(offsets[j][0]), Median(offsets[j][1]), Median(offsets[j][2]));
  }
  // Parents come before their children in HumanEva-15 order: rebuilding a
  // frame's joints in index order lets a rebuilt parent carry its child.
  std::vector<PoseFault> order = audit.faults;
  std::stable_sort(
      order.begin(), order.end(), [](const PoseFault& a, const PoseFault& b) {
        return a.frame != b.frame ? a.frame < b.frame : a.joint < b.joint;
      });
  int rebuilt = 0;
  for (const PoseFault& f : order) {
    const auto it = row_of.find(f.frame);
    if (it == row_of.end()) continue;
    const std::size_t i = it->second;
    if (DefinesBodyAxes(f.joint) || !axes[i] || !median_offset[f.joint]) {
      if (unrepaired) unrepaired->push_back(f);
      continue;
    }
    Joints& p = poses->poses[i];
    p.col(f.joint) =
        p.col(kJointParents[f.joint]) + *axes[i] * *median_offset[f.joint];
    ++rebuilt;
  }
  return rebuilt;
}

}  // namespace posestream::core
