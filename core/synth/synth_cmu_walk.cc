#include "core/synth/synth_cmu_walk.h"

#include <Eigen/Geometry>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/formats/acclaim_mocap.h"

namespace posestream::core {
namespace {

// CMU's Y-up frame to ours (z up), a proper rotation.
const Eigen::Matrix3d kToWorld =
    (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();

struct BoneIds {
  int lhip, rhip, thorax, upperneck, head, lclav, rclav, lhum, rhum, lrad, rrad,
      lfem, rfem, ltib, rtib, lfoot, rfoot, ltoes, rtoes, lhand, rhand, lwrist;
};

absl::StatusOr<BoneIds> FindBones(const AsfSkeleton& s,
                                  const std::string& path) {
  BoneIds ids;
  struct Want {
    const char* name;
    int* slot;
  };
  const Want wants[] = {
      {"lhipjoint", &ids.lhip},  {"rhipjoint", &ids.rhip},
      {"thorax", &ids.thorax},   {"upperneck", &ids.upperneck},
      {"head", &ids.head},       {"lclavicle", &ids.lclav},
      {"rclavicle", &ids.rclav}, {"lhumerus", &ids.lhum},
      {"rhumerus", &ids.rhum},   {"lradius", &ids.lrad},
      {"rradius", &ids.rrad},    {"lfemur", &ids.lfem},
      {"rfemur", &ids.rfem},     {"ltibia", &ids.ltib},
      {"rtibia", &ids.rtib},     {"lfoot", &ids.lfoot},
      {"rfoot", &ids.rfoot},     {"ltoes", &ids.ltoes},
      {"rtoes", &ids.rtoes},     {"lhand", &ids.lhand},
      {"rhand", &ids.rhand},     {"lwrist", &ids.lwrist}};
  for (const Want& w : wants) {
    const auto b = s.BoneIndex(w.name);
    if (!b)
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": no bone '", w.name, "' (a CMU skeleton is expected)"));
    *w.slot = *b;
  }
  return ids;
}

Eigen::Matrix3d SegmentFrame(const Eigen::Vector3d& left,
                             const Eigen::Vector3d& right,
                             const Eigen::Vector3d& up) {
  const Eigen::Vector3d x = (right - left).normalized();
  const Eigen::Vector3d z = (up - up.dot(x) * x).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

// One frame in world mm (before placement), from CMU bone ends in ASF mm.
WalkFrame MapFrame(const AcclaimPose& p, const BoneIds& b,
                   const std::array<Eigen::Vector3d, 2>& heel_offset) {
  auto end = [&](int bone) -> Eigen::Vector3d {
    return kToWorld * p.bone_end[bone];
  };
  WalkFrame f;
  Joints& j = f.joints;
  j.col(kLHip) = end(b.lhip);
  j.col(kRHip) = end(b.rhip);
  j.col(kPelvis) = 0.5 * (j.col(kLHip) + j.col(kRHip));
  j.col(kThorax) = end(b.thorax);
  j.col(kHead) = 0.5 * (end(b.upperneck) + end(b.head));
  j.col(kLShoulder) = end(b.lclav);
  j.col(kRShoulder) = end(b.rclav);
  j.col(kLElbow) = end(b.lhum);
  j.col(kRElbow) = end(b.rhum);
  j.col(kLWrist) = end(b.lrad);
  j.col(kRWrist) = end(b.rrad);
  j.col(kLKnee) = end(b.lfem);
  j.col(kRKnee) = end(b.rfem);
  j.col(kLAnkle) = end(b.ltib);
  j.col(kRAnkle) = end(b.rtib);
  const int feet[2] = {b.lfoot, b.rfoot};
  f.toe = {end(b.ltoes), end(b.rtoes)};
  f.hand = {end(b.lhand), end(b.rhand)};
  for (int s = 0; s < 2; ++s) {
    f.heel[s] = j.col(s == 0 ? kLAnkle : kRAnkle) +
                kToWorld * p.bone_rotation[feet[s]] * heel_offset[s];
  }
  const Eigen::Vector3d up = j.col(kThorax) - j.col(kPelvis);
  f.pelvis_rotation = SegmentFrame(j.col(kLHip), j.col(kRHip), up);
  f.chest_rotation = SegmentFrame(j.col(kLShoulder), j.col(kRShoulder), up);
  return f;
}

WalkFrame Lerp(const WalkFrame& a, const WalkFrame& b, double w) {
  WalkFrame f = a;
  f.joints = (1 - w) * a.joints + w * b.joints;
  for (int s = 0; s < 2; ++s) {
    f.toe[s] = (1 - w) * a.toe[s] + w * b.toe[s];
    f.heel[s] = (1 - w) * a.heel[s] + w * b.heel[s];
    f.hand[s] = (1 - w) * a.hand[s] + w * b.hand[s];
  }
  const Eigen::Vector3d up = f.joints.col(kThorax) - f.joints.col(kPelvis);
  f.pelvis_rotation =
      SegmentFrame(f.joints.col(kLHip), f.joints.col(kRHip), up);
  f.chest_rotation =
      SegmentFrame(f.joints.col(kLShoulder), f.joints.col(kRShoulder), up);
  return f;
}

void Transform(const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
               WalkFrame* f) {
  f->joints = (r * f->joints).colwise() + t;
  for (int s = 0; s < 2; ++s) {
    f->toe[s] = r * f->toe[s] + t;
    f->heel[s] = r * f->heel[s] + t;
    f->hand[s] = r * f->hand[s] + t;
  }
  f->pelvis_rotation = r * f->pelvis_rotation;
  f->chest_rotation = r * f->chest_rotation;
}

}  // namespace

absl::Status CmuWalkOptions::Validate() const {
  if (asf_path.empty() || amc_path.empty())
    return absl::InvalidArgumentError("cmu walk: ASF and AMC paths are needed");
  if (!(source_fps > 0 && source_fps <= 1000 && fps > 0 && fps <= source_fps))
    return absl::InvalidArgumentError(
        "cmu walk: need 0 < fps <= source_fps <= 1000");
  if (!centre.allFinite() || !std::isfinite(heading))
    return absl::InvalidArgumentError("cmu walk: placement must be finite");
  return absl::OkStatus();
}

absl::StatusOr<CmuWalk> LoadCmuWalk(const CmuWalkOptions& o) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  absl::StatusOr<AsfSkeleton> skel = ReadAsfFile(o.asf_path);
  if (!skel.ok()) return skel.status();
  absl::StatusOr<AmcMotion> amc = ReadAmcFile(o.amc_path, *skel);
  if (!amc.ok()) return amc.status();
  absl::StatusOr<BoneIds> ids = FindBones(*skel, o.asf_path);
  if (!ids.ok()) return ids.status();
  const BoneIds& b = *ids;

  // Proportions and the heel from the rest pose (ASF frame, mm).
  const AcclaimPose rest = RestPose(*skel);
  const double mm = skel->mm_per_unit;
  std::array<Eigen::Vector3d, 2> heel_offset;
  const int tibias[2] = {b.ltib, b.rtib}, feet[2] = {b.lfoot, b.rfoot},
            toes[2] = {b.ltoes, b.rtoes};
  double lowest = 1e18;
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d ankle = rest.bone_end[tibias[s]];
    const Eigen::Vector3d ball = rest.bone_end[feet[s]] - ankle;
    // Behind the ankle by a third of the ball's reach, as low as the ball.
    heel_offset[s] =
        Eigen::Vector3d(-0.35 * ball.x(), ball.y(), -0.35 * ball.z());
    lowest = std::min(
        {lowest, rest.bone_end[feet[s]].y(), rest.bone_end[toes[s]].y()});
  }
  CmuWalk walk;
  SynthBody& body = walk.body;
  const WalkFrame rest_frame = MapFrame(rest, b, heel_offset);
  const Joints& rj = rest_frame.joints;
  body.height = rest.bone_end[b.head].y() - lowest;
  body.thigh = skel->bones[b.lfem].length * mm;
  body.shank = skel->bones[b.ltib].length * mm;
  body.upper_arm = skel->bones[b.lhum].length * mm;
  body.forearm = skel->bones[b.lrad].length * mm;
  body.hand = skel->bones[b.lwrist].length * mm;
  body.hip_half_width = 0.5 * (rj.col(kRHip) - rj.col(kLHip)).norm();
  body.hip_drop = 0;
  body.spine = (rj.col(kThorax) - rj.col(kPelvis)).norm();
  body.shoulder_half_width =
      0.5 * (rj.col(kRShoulder) - rj.col(kLShoulder)).norm();
  body.shoulder_drop =
      rj(2, kThorax) - 0.5 * (rj(2, kLShoulder) + rj(2, kRShoulder));
  body.neck_to_head = (rj.col(kHead) - rj.col(kThorax)).norm();
  body.ankle_height = rest.bone_end[b.ltib].y() - lowest;
  const SynthBody scaled = SynthBody::ForHeight(body.height);
  body.foot_forward = scaled.foot_forward;
  body.foot_back = scaled.foot_back;

  std::vector<WalkFrame> source;
  source.reserve(amc->frames.size());
  for (const AmcFrame& f : amc->frames)
    source.push_back(MapFrame(ForwardKinematics(*skel, f), b, heel_offset));
  const double duration = (source.size() - 1) / o.source_fps;
  for (int k = 0;; ++k) {
    const double t = k / o.fps;
    if (t > duration + 1e-9) break;
    const double x = t * o.source_fps;
    const int i = std::min(static_cast<int>(std::floor(x)),
                           static_cast<int>(source.size()) - 1);
    const double w = x - i;
    walk.frames.push_back(i + 1 < static_cast<int>(source.size()) && w > 1e-9
                              ? Lerp(source[i], source[i + 1], w)
                              : source[i]);
  }

  // Placement: turn the overall travel to `heading`, the path's middle to
  // `centre`, the lowest foot point to the floor.
  const Eigen::Vector3d first = walk.frames.front().joints.col(kPelvis),
                        last = walk.frames.back().joints.col(kPelvis);
  const double travel = std::atan2(last.y() - first.y(), last.x() - first.x());
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(o.heading - travel, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  const Eigen::Vector3d middle = turn * (0.5 * (first + last));
  double floor = 1e18;
  for (const WalkFrame& f : walk.frames) {
    for (int s = 0; s < 2; ++s)
      floor = std::min({floor, f.toe[s].z(), f.heel[s].z()});
  }
  const Eigen::Vector3d shift(o.centre.x() - middle.x(),
                              o.centre.y() - middle.y(), -floor);
  for (WalkFrame& f : walk.frames) Transform(turn, shift, &f);
  for (std::size_t k = 0; k < walk.frames.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1,
                      c = std::min(k + 1, walk.frames.size() - 1);
    const Eigen::Vector3d v =
        walk.frames[c].joints.col(kPelvis) - walk.frames[a].joints.col(kPelvis);
    walk.frames[k].heading = std::atan2(v.y(), v.x());
  }
  return walk;
}

}  // namespace posestream::core
