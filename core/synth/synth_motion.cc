#include "core/synth/synth_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/status/status.h"
#include "core/synth/synth_random.h"

namespace posestream::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

Eigen::Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// A Gaussian bump on the gait cycle: `centre` and `width` in fractions of a
// cycle.
double Bump(double phase, double centre, double width) {
  double d = phase / (2 * kPi) - centre;
  d -= std::round(d);
  return std::exp(-0.5 * (d / width) * (d / width));
}

// Smooth random multipliers: one value per gait cycle, blended with a cosine
// ramp.
class CycleNoise {
 public:
  CycleNoise(SynthRng& rng, double spread, int cycles) {
    for (int i = 0; i < cycles + 2; ++i)
      knots_.push_back(1.0 + spread * rng.Normal());
  }
  double At(double cycle) const {
    const int k = std::clamp(static_cast<int>(std::floor(cycle)), 0,
                             static_cast<int>(knots_.size()) - 2);
    const double f = std::clamp(cycle - k, 0.0, 1.0);
    const double w = 0.5 - 0.5 * std::cos(kPi * f);
    return knots_[k] * (1 - w) + knots_[k + 1] * w;
  }

 private:
  std::vector<double> knots_;
};

// The per-step changes of the varied walk, drawn from their own stream so
// that the standard walk's numbers are untouched. Disabled, every factor is
// exactly 1 and every offset exactly 0, which leaves the standard walk's
// arithmetic bit for bit as it was.
class StepVariation {
 public:
  enum Factor {
    kSpeed,
    kStride,
    kHip,
    kKnee,
    kArmLeft,
    kArmRight,
    kElbow,       // offset, deg
    kAbduction,   // offset, deg
    kStepWidth,   // offset, deg
    kLean,        // offset, deg
    kSideLean,    // offset, deg
    kChestTwist,  // offset, deg
    kShrug,       // offset, mm
    kHeadPitch,   // offset, deg
    kTurn,        // heading wander, per unit spread
    kNumFactors
  };
  StepVariation(uint64_t seed, double spread, int steps)
      : enabled_(spread > 0) {
    if (!enabled_) return;
    SynthRng rng(Rng::Derive(seed, 0x57E9));
    // Relative spreads for the multipliers, and scales (deg, mm) for the
    // offsets at spread 1; together they decide how many PCA components the
    // walk needs.
    static constexpr double kScale[kNumFactors] = {
        0.6, 0.6, 1.0, 0.8, 1.6, 1.6, 40, 25, 12, 25, 20, 25, 60, 45, 1.0};
    for (int f = 0; f < kNumFactors; ++f) {
      const bool multiplier = f <= kArmRight;
      // Offsets wander slowly (a knot every other step) and are not centred
      // on zero for ever: a walker's habits drift.
      const int knots = multiplier ? steps + 2 : steps / 2 + 3;
      for (int k = 0; k < knots; ++k) {
        const double n = rng.Normal();
        // The turn rate's spread is the path's own option (heading_wander).
        knots_[f].push_back(multiplier   ? 1.0 + spread * kScale[f] * n
                            : f == kTurn ? n
                                         : spread * kScale[f] * n);
      }
    }
  }
  // The factor at a point of the walk (`cycle` in gait cycles).
  double At(Factor f, double cycle) const {
    if (!enabled_) return f <= kArmRight ? 1.0 : 0.0;
    const double x = f <= kArmRight ? 2 * cycle : cycle;
    const std::vector<double>& k = knots_[f];
    const int i = std::clamp(static_cast<int>(std::floor(x)), 0,
                             static_cast<int>(k.size()) - 2);
    const double t = std::clamp(x - i, 0.0, 1.0);
    const double w = 0.5 - 0.5 * std::cos(kPi * t);
    const double v = k[i] * (1 - w) + k[i + 1] * w;
    return f <= kArmRight ? std::max(v, 0.3) : v;
  }
  bool enabled() const { return enabled_; }

 private:
  bool enabled_;
  std::vector<double> knots_[kNumFactors];
};

// The kWander path: a walker at `position` heading `heading` steers towards
// the current waypoint, turning no tighter than the option's radius, with a
// wander of the turn rate on top.
class Steering {
 public:
  Steering(const WalkOptions& o)
      : o_(o), rng_(Rng::Derive(o.seed, 0x9A7B)), waypoints_(o.waypoints) {
    position_ = o.start_position;
    heading_ = o.start_heading;
  }
  const Eigen::Vector2d& position() const { return position_; }
  double heading() const { return heading_; }
  void Advance(double distance, double wander) {
    if (next_ >= waypoints_.size()) waypoints_.push_back(Draw());
    const Eigen::Vector2d to = waypoints_[next_] - position_;
    if (to.norm() < o_.waypoint_reach) {
      ++next_;
    }
    const double want = std::atan2(to.y(), to.x());
    double turn = std::remainder(want - heading_, 2 * kPi);
    const double max_turn = distance / o_.min_turn_radius;
    turn = std::clamp(turn, -max_turn, max_turn);
    heading_ += turn + wander;
    position_ +=
        distance * Eigen::Vector2d(std::cos(heading_), std::sin(heading_));
  }

 private:
  // A waypoint inside the ellipse, at least a metre from the last one so that
  // the walker has somewhere to go.
  Eigen::Vector2d Draw() {
    const Eigen::Vector2d last =
        waypoints_.empty() ? position_ : waypoints_.back();
    for (int tries = 0;; ++tries) {
      const double a = rng_.Uniform(0, 2 * kPi), r = std::sqrt(rng_.Uniform());
      const Eigen::Vector2d p(o_.ellipse_a * r * std::cos(a),
                              o_.ellipse_b * r * std::sin(a));
      if ((p - last).norm() > 1000 || tries > 50) return p;
    }
  }
  const WalkOptions& o_;
  SynthRng rng_;
  std::vector<Eigen::Vector2d> waypoints_;
  std::size_t next_ = 0;
  Eigen::Vector2d position_;
  double heading_;
};

}  // namespace

SynthBody SynthBody::ForHeight(double height_mm) {
  SynthBody b;
  const double s = height_mm / 1750.0;
  b.height = height_mm;
  for (double* v :
       {&b.hip_half_width, &b.hip_drop, &b.thigh, &b.shank, &b.ankle_height,
        &b.foot_forward, &b.foot_back, &b.spine, &b.shoulder_half_width,
        &b.shoulder_drop, &b.upper_arm, &b.forearm, &b.hand, &b.neck_to_head}) {
    *v *= s;
  }
  return b;
}

absl::Status WalkOptions::Validate() const {
  if (frames < 1 || frames > 1000000)
    return absl::InvalidArgumentError("walk: frames must be in 1..1000000");
  if (!(fps > 0 && fps <= 1000))
    return absl::InvalidArgumentError("walk: fps must be in (0, 1000]");
  if (!(speed >= 100 && speed <= 5000))
    return absl::InvalidArgumentError("walk: speed must be in 100..5000 mm/s");
  if (!(ellipse_a >= 300 && ellipse_b >= 300))
    return absl::InvalidArgumentError(
        "walk: ellipse semi-axes must be >= 300 mm");
  if (!(stride_length >= 300 && stride_length <= 3000)) {
    return absl::InvalidArgumentError(
        "walk: stride_length must be in 300..3000 mm");
  }
  if (!(variation >= 0 && variation <= 0.5))
    return absl::InvalidArgumentError("walk: variation must be in 0..0.5");
  if (!(step_variation >= 0 && step_variation <= 0.5))
    return absl::InvalidArgumentError("walk: step_variation must be in 0..0.5");
  if (!(min_turn_radius >= 100 && heading_wander >= 0 && heading_wander <= 3 &&
        waypoint_reach >= 50)) {
    return absl::InvalidArgumentError(
        "walk: min_turn_radius >= 100 mm, heading_wander in 0..3 rad/s and "
        "waypoint_reach >= 50 mm");
  }
  for (const Eigen::Vector2d& w : waypoints) {
    if (!w.allFinite() || w.cwiseAbs().maxCoeff() > 20000)
      return absl::InvalidArgumentError(
          "walk: waypoints must lie within 20 m of the origin");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<WalkFrame>> GenerateWalk(const WalkOptions& o,
                                                    const SynthBody& b) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  SynthRng rng(o.seed);
  const double dt = 1.0 / o.fps;
  const int cycles =
      static_cast<int>(o.frames * dt * o.speed / o.stride_length) + 4;
  // One smooth multiplier per quantity that varies from cycle to cycle.
  const CycleNoise speed_noise(rng, 0.5 * o.variation, cycles),
      stride_noise(rng, 0.5 * o.variation, cycles),
      hip_amp(rng, o.variation, cycles), knee_amp(rng, o.variation, cycles),
      arm_amp(rng, 2 * o.variation, cycles),
      elbow_amp(rng, 1.5 * o.variation, cycles),
      sway_amp(rng, 2 * o.variation, cycles),
      lean_amp(rng, 2 * o.variation, cycles);
  const double arm_asymmetry = 1.0 + 0.1 * rng.Normal();
  const StepVariation step(o.seed, o.step_variation, 2 * cycles);
  Steering steering(o);

  std::vector<WalkFrame> out;
  out.reserve(o.frames);
  double theta = o.start_angle;  // position on the ellipse
  double phase = rng.Uniform(0, 2 * kPi);
  double cycle = 0;
  for (int f = 0; f < o.frames; ++f) {
    using SV = StepVariation;
    const double v =
        o.speed * speed_noise.At(cycle) * step.At(SV::kSpeed, cycle);
    const double stride =
        o.stride_length * stride_noise.At(cycle) * step.At(SV::kStride, cycle);
    const Eigen::Vector2d tangent(-o.ellipse_a * std::sin(theta),
                                  o.ellipse_b * std::cos(theta));
    const bool wander = o.path == WalkPath::kWander;
    const double heading =
        wander ? steering.heading() : std::atan2(tangent.y(), tangent.x());
    const Eigen::Vector2d centre =
        wander ? steering.position()
               : Eigen::Vector2d(o.ellipse_a * std::cos(theta),
                                 o.ellipse_b * std::sin(theta));

    // Joint angles (rad) for each side; the left side runs half a cycle behind.
    struct Side {
      double hip, knee, ankle, shoulder, elbow;
    };
    Side side[2];
    for (int s = 0; s < 2; ++s) {
      const double p = phase + (s == 0 ? kPi : 0.0);
      const double hip = (8 + 21 * hip_amp.At(cycle) *
                                  step.At(SV::kHip, cycle) * std::cos(p)) *
                         kDeg;
      const double knee = (4 + 14 * Bump(p, 0.12, 0.07) +
                           56 * knee_amp.At(cycle) * step.At(SV::kKnee, cycle) *
                               Bump(p, 0.72, 0.12)) *
                          kDeg;
      const double ankle =
          (-4 * Bump(p, 0.05, 0.05) + 8 * Bump(p, 0.45, 0.1) -
           18 * Bump(p, 0.63, 0.05) + 4 * Bump(p, 0.85, 0.08)) *
          kDeg;
      const double arm_scale =
          arm_amp.At(cycle) * (s == 0 ? arm_asymmetry : 1.0) *
          step.At(s == 0 ? SV::kArmLeft : SV::kArmRight, cycle);
      const double shoulder = (3 - 17 * arm_scale * std::cos(p)) * kDeg;
      const double elbow =
          (18 + 14 * elbow_amp.At(cycle) * (0.5 - 0.5 * std::cos(p + kPi)) +
           std::abs(step.At(SV::kElbow, cycle))) *
          kDeg;
      side[s] = {hip, knee, ankle, shoulder, elbow};
    }
    const double pelvis_yaw = 5 * kDeg * std::cos(phase);
    const double pelvis_list = 3 * kDeg * std::sin(2 * phase);
    const double chest_yaw =
        -4 * kDeg * std::cos(phase) + step.At(SV::kChestTwist, cycle) * kDeg;
    const double lean =
        (4 + 1.5 * std::cos(2 * phase)) * kDeg * lean_amp.At(cycle) +
        step.At(SV::kLean, cycle) * kDeg;
    const double side_lean = step.At(SV::kSideLean, cycle) * kDeg;
    const double head_pitch = step.At(SV::kHeadPitch, cycle) * kDeg;
    const double shrug = step.At(SV::kShrug, cycle);
    const double abduction = std::abs(step.At(SV::kAbduction, cycle)) * kDeg;
    const double step_width = step.At(SV::kStepWidth, cycle) * kDeg;

    // Body frame: x right, y forward, z up; origin at the pelvis.
    const Eigen::Matrix3d pelvis_r = Rz(pelvis_yaw) * Ry(pelvis_list);
    const Eigen::Matrix3d trunk_r =
        step.enabled() ? Eigen::Matrix3d(Ry(side_lean) * Rx(-lean)) : Rx(-lean);
    const Eigen::Matrix3d chest_r = trunk_r * Rz(chest_yaw);
    Eigen::Matrix<double, 3, kNumJoints> local;
    local.col(kPelvis).setZero();
    local.col(kThorax) = trunk_r * Eigen::Vector3d(0, 0, b.spine);
    local.col(kHead) =
        local.col(kThorax) +
        Rx(-0.5 * lean - head_pitch) * Eigen::Vector3d(0, 25, b.neck_to_head);
    std::array<Eigen::Vector3d, 2> toe, heel, hand;
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? -1.0 : 1.0;  // left is -x
      const Side& a = side[s];
      const int hip = s == 0 ? kLHip : kRHip, knee = s == 0 ? kLKnee : kRKnee;
      const int ankle = s == 0 ? kLAnkle : kRAnkle;
      const int shoulder = s == 0 ? kLShoulder : kRShoulder,
                elbow = s == 0 ? kLElbow : kRElbow;
      const int wrist = s == 0 ? kLWrist : kRWrist;
      local.col(hip) =
          pelvis_r * Eigen::Vector3d(sign * b.hip_half_width, 0, -b.hip_drop);
      const Eigen::Matrix3d thigh_r =
          pelvis_r * Ry(-sign * (3 * kDeg + step_width)) * Rx(a.hip);
      local.col(knee) =
          local.col(hip) + thigh_r * Eigen::Vector3d(0, 0, -b.thigh);
      const Eigen::Matrix3d shank_r = thigh_r * Rx(-a.knee);
      local.col(ankle) =
          local.col(knee) + shank_r * Eigen::Vector3d(0, 0, -b.shank);
      const Eigen::Matrix3d foot_r =
          shank_r * Rx(a.ankle) * Rz(-sign * 8 * kDeg);
      toe[s] = local.col(ankle) +
               foot_r * Eigen::Vector3d(0, b.foot_forward, -b.ankle_height);
      heel[s] = local.col(ankle) +
                foot_r * Eigen::Vector3d(0, -b.foot_back, -b.ankle_height);
      local.col(shoulder) =
          local.col(kThorax) +
          chest_r * Eigen::Vector3d(sign * b.shoulder_half_width, 0,
                                    -b.shoulder_drop + shrug);
      const Eigen::Matrix3d upper_r =
          chest_r * Ry(-sign * (9 * kDeg + abduction)) * Rx(a.shoulder);
      local.col(elbow) =
          local.col(shoulder) + upper_r * Eigen::Vector3d(0, 0, -b.upper_arm);
      const Eigen::Matrix3d fore_r =
          upper_r * Rx(a.elbow) * Ry(sign * 6 * kDeg);
      local.col(wrist) =
          local.col(elbow) + fore_r * Eigen::Vector3d(0, 0, -b.forearm);
      hand[s] =
          local.col(wrist) + fore_r * Eigen::Vector3d(0, 0, -0.5 * b.hand);
    }
    // Bob: the lower foot rests on the floor. Sway: the pelvis moves over the
    // stance leg.
    double lowest = 0;
    for (int s = 0; s < 2; ++s)
      lowest = std::min({lowest, toe[s].z(), heel[s].z()});
    const double sway = 22 * sway_amp.At(cycle) * std::sin(phase);
    const Eigen::Vector3d offset(sway, 0, -lowest);
    const Eigen::Matrix3d world_r = Rz(heading - kPi / 2);
    const Eigen::Vector3d root(centre.x(), centre.y(), 0);
    WalkFrame frame;
    for (int j = 0; j < kNumJoints; ++j)
      frame.joints.col(j) = world_r * (local.col(j) + offset) + root;
    for (int s = 0; s < 2; ++s) {
      frame.toe[s] = world_r * (toe[s] + offset) + root;
      frame.heel[s] = world_r * (heel[s] + offset) + root;
      frame.hand[s] = world_r * (hand[s] + offset) + root;
    }
    frame.pelvis_rotation = world_r * pelvis_r;
    frame.chest_rotation = world_r * chest_r;
    frame.gait_phase = std::fmod(phase, 2 * kPi);
    frame.heading = heading;
    out.push_back(frame);

    // Advance along the path by arc length and along the gait cycle by stride.
    if (wander) {
      steering.Advance(v * dt,
                       o.heading_wander * step.At(SV::kTurn, cycle) * dt);
    }
    theta += v * dt / tangent.norm();
    phase += 2 * kPi * v * dt / stride;
    cycle += v * dt / stride;
  }
  return out;
}

}  // namespace posestream::core
