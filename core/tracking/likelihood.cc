#include "core/tracking/likelihood.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace posestream::core {
namespace {

// std::lround (halves away from zero) without its library call; false for
// values no image has a pixel at (including NaN).
bool RoundToPixel(double x, int* out) {
  if (!(std::abs(x) < 1e9)) return false;
  const double whole = std::floor(x);
  const double fraction = x - whole;  // exact
  // Bitwise, not short-circuit: half of the fractions are above 0.5, so a
  // branch here is mispredicted about every other point.
  *out = static_cast<int>(whole) +
         static_cast<int>((fraction > 0.5) | ((fraction == 0.5) & (x > 0)));
  return true;
}

// Criterion I's segments, forearms and shins first and each from its far
// end: hands and feet leave the silhouette most often, so a failing particle
// is found after few points. The order cannot change the answer.
constexpr int kLimbs[8][2] = {{kLElbow, kLWrist},    {kRElbow, kRWrist},
                              {kLKnee, kLAnkle},     {kRKnee, kRAnkle},
                              {kLShoulder, kLElbow}, {kRShoulder, kRElbow},
                              {kLHip, kLKnee},       {kRHip, kRKnee}};

}  // namespace

absl::Status Likelihood::Options::Validate() const {
  if (!(a >= 0 && b >= 0 && std::isfinite(a) && std::isfinite(b))) {
    return absl::InvalidArgumentError(
        "likelihood weights a and b must be finite and not negative");
  }
  if (!(alpha >= 0 && alpha <= 1))
    return absl::InvalidArgumentError("alpha must be in [0, 1]");
  if (limb_samples < 2 || limb_samples > 50)
    return absl::InvalidArgumentError("limb_samples must be in 2..50");
  if (!(limb_outside_share >= 0 && limb_outside_share <= 1))
    return absl::InvalidArgumentError("limb_outside_share must be in [0, 1]");
  if (ring_points < 4 || ring_points > 64)
    return absl::InvalidArgumentError("ring_points must be in 4..64");
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<Likelihood>> Likelihood::Create(
    const Options& options, const Camera& camera, const BodyShape& shape,
    const JointBounds& bounds, double render_scale) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = shape.Validate(); !s.ok()) return s;
  if (!(render_scale > 0 && render_scale <= 1))
    return absl::InvalidArgumentError("render_scale must be in (0, 1]");
  BodyRenderer::Options ro;
  ro.ring_points = options.ring_points;
  ro.outline = options.outline;
  ro.tangent_widen = options.tangent_widen;
  ro.mark_outline = false;  // Evaluate reads it word by word
  absl::StatusOr<std::unique_ptr<BodyRenderer>> renderer =
      BodyRenderer::Create(ro);
  if (!renderer.ok()) return renderer.status();
  return std::unique_ptr<Likelihood>(new Likelihood(
      options, camera, shape, bounds, render_scale, std::move(*renderer)));
}

Likelihood::Likelihood(const Options& options, const Camera& camera,
                       const BodyShape& shape, const JointBounds& bounds,
                       double render_scale,
                       std::unique_ptr<BodyRenderer> renderer)
    : options_(options),
      camera_(camera),
      small_camera_(camera.Scaled(render_scale)),
      shape_(shape),
      bounds_(bounds),
      renderer_(std::move(renderer)) {
  const int n = options_.limb_samples;
  for (int i = 0; i < n; ++i)
    limb_fractions_.push_back(static_cast<double>(i) / (n - 1));
  allowed_outside_ = static_cast<int>(
      std::floor(options_.limb_outside_share * std::size(kLimbs) * n));
}

bool Likelihood::ProjectJoint(const Joints& world, int j,
                              Joints2d* pixels) const {
  Eigen::Vector2d px;
  if (!camera_.ProjectCameraPoint(camera_.WorldToCamera(world.col(j)), &px))
    return false;
  pixels->col(j) = px;
  return true;
}

bool Likelihood::ProjectJoints(const Joints& world, Joints2d* pixels) const {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!ProjectJoint(world, j, pixels)) return false;
  }
  return true;
}

bool Likelihood::PassesCriteria(const Joints& world, const ImageEvidence& e,
                                bool limbs_inside, bool head_and_foot) const {
  Joints2d px;
  if (head_and_foot && !HeadAndFootPass(world, e, &px)) return false;
  return RestPasses(world, e, limbs_inside, head_and_foot, &px);
}

bool Likelihood::HeadAndFootPass(const Joints& world, const ImageEvidence& e,
                                 Joints2d* px) const {
  return ProjectJoint(world, kHead, px) && ProjectJoint(world, kLAnkle, px) &&
         ProjectJoint(world, kRAnkle, px) && HeadAndFootInBounds(*px, e);
}

bool Likelihood::RestPasses(const Joints& world, const ImageEvidence& e,
                            bool limbs_inside, bool head_and_foot_projected,
                            Joints2d* px) const {
  for (int j = 0; j < kNumJoints; ++j) {
    const bool done = head_and_foot_projected &&
                      (j == kHead || j == kLAnkle || j == kRAnkle);
    if (!done && !ProjectJoint(world, j, px)) return false;
  }
  return !limbs_inside || LimbsInside(*px, e);
}

bool Likelihood::LimbsInside(const Joints2d& px, const ImageEvidence& e) const {
  if (!e.has_person) return true;  // nothing to test against
  const int n = options_.limb_samples;
  // The reduction is 1, 2 or 4: a shift, not a division, per point.
  const int shift = std::countr_zero(static_cast<unsigned>(e.reduction));
  int outside_left = allowed_outside_;
  for (const auto& limb : kLimbs) {
    const Eigen::Vector2d a = px.col(limb[0]), b = px.col(limb[1]);
    for (int i = n - 1; i >= 0; --i) {
      const Eigen::Vector2d p = a + (b - a) * limb_fractions_[i];
      int u, v;
      if (!RoundToPixel(p.x(), &u) || !RoundToPixel(p.y(), &v) || u < 0 ||
          v < 0) {
        if (--outside_left < 0) return false;
        continue;
      }
      // The frame pixel's grid pixel (u, v >= 0).
      u >>= shift;
      v >>= shift;
      if (u >= e.dilated.cols || v >= e.dilated.rows ||
          !e.dilated.at<uint8_t>(v, u)) {
        if (--outside_left < 0) return false;
      }
    }
  }
  return true;
}

void Likelihood::NormalisedHeadFoot(const Joints2d& px, const cv::Rect& box,
                                    double* head_y, double* foot_y) {
  const double h = std::max(1, box.height);
  *head_y = (px(1, kHead) - box.y) / h;
  *foot_y = (std::max(px(1, kLAnkle), px(1, kRAnkle)) - box.y) / h;
}

bool Likelihood::HeadAndFootInBounds(const Joints2d& px,
                                     const ImageEvidence& e) const {
  if (!e.has_person) return true;
  double head, foot;
  NormalisedHeadFoot(px, e.bounds, &head, &foot);
  return head >= bounds_.head_min && head <= bounds_.head_max &&
         foot >= bounds_.foot_min && foot <= bounds_.foot_max;
}

double Likelihood::HeadAndFootAgreement(const Joints2d& px,
                                        const ImageEvidence& e,
                                        double margin) const {
  if (!e.has_person) return 0;
  double head, foot;
  NormalisedHeadFoot(px, e.bounds, &head, &foot);
  const double outside =
      std::max({0.0, bounds_.head_min - head, head - bounds_.head_max,
                bounds_.foot_min - foot, foot - bounds_.foot_max});
  return std::clamp(1 - outside / margin, 0.0, 1.0);
}

std::optional<Eigen::Vector3d> Likelihood::SilhouetteFootOnFloor(
    const ImageEvidence& e) const {
  if (!e.has_person || e.bounds.y + e.bounds.height >= camera_.height() - 1)
    return std::nullopt;
  const Eigen::Vector2d foot(e.bounds.x + 0.5 * e.bounds.width,
                             e.bounds.y + e.bounds.height - 1);
  return camera_.IntersectGround(foot, 0.0);
}

double Likelihood::FootPointAgreement(const Joints& world,
                                      const ImageEvidence& e, double free_mm,
                                      double scale_mm) const {
  const std::optional<Eigen::Vector3d> floor = SilhouetteFootOnFloor(e);
  if (!floor) return 1;
  const Eigen::Vector2d c = camera_.centre().head<2>();
  // The box's bottom row is the foot lowest in the image, which is not
  // always the one lowest in the world: walking along the camera ray, the
  // near foot lifting off sits below the planted far one in the picture
  // (the standard walk's false losses at frames 561-580 of seed 2's C1).
  const std::optional<Eigen::Vector2d> l = camera_.Project(world.col(kLAnkle)),
                                       r = camera_.Project(world.col(kRAnkle));
  const int lower =
      l && r ? ((*l).y() > (*r).y() ? kLAnkle : kRAnkle)
             : (world(2, kLAnkle) < world(2, kRAnkle) ? kLAnkle : kRAnkle);
  const double off = std::abs((world.col(lower).head<2>() - c).norm() -
                              (floor->head<2>() - c).norm());
  const double beyond = std::max(0.0, off - free_mm) / scale_mm;
  return std::exp(-0.5 * beyond * beyond);
}

LikelihoodTerms Likelihood::Evaluate(const Joints& world,
                                     const ImageEvidence& e) const {
  return Evaluate(world, e, &scratch_);
}

LikelihoodTerms Likelihood::Evaluate(const Joints& world,
                                     const ImageEvidence& e,
                                     RenderedBody* scratch) const {
  LikelihoodTerms t;
  if (!renderer_->Render(world, shape_, small_camera_, scratch).ok() ||
      scratch->bounds.area() == 0) {
    t.e_sil = 1;
    t.e_edge = e.tau;
  } else {
    const cv::Rect& r = scratch->bounds;
    const int w0 = BitMask::FirstWord(r), w1 = BitMask::LastWord(r);
    int64_t overlap = 0, model = 0, outline_points = 0;
    // The distances are 0 or at least 1 px, floats below 2^8, so every
    // partial sum of a few thousand of them is exact in a double and the
    // order of the sum cannot change it.
    double edge_sum = 0;
    for (int y = r.y; y < r.y + r.height; ++y) {
      const uint64_t* m = scratch->mask.row(y);
      const uint64_t* s = e.small_silhouette.row(y);
      const float* dist = e.small_distance.ptr<float>(y);
      for (int w = w0; w <= w1; ++w) {
        const uint64_t outline = OutlineWord(scratch->mask, y, w);
        model += std::popcount(m[w]);
        overlap += std::popcount(m[w] & s[w]);
        outline_points += std::popcount(outline);
        const float* d = dist + 64 * w;
        double word_sum = 0;
        for (uint64_t bits = outline; bits != 0; bits &= bits - 1) {
          word_sum += d[std::countr_zero(bits)];
        }
        edge_sum += word_sum;
      }
    }
    const double Y = static_cast<double>(overlap),
                 B = static_cast<double>(model - overlap);
    const double R = std::max(0.0, e.small_area - Y);
    const double a = options_.alpha;
    t.e_sil = (B + Y > 0 ? (1 - a) * B / (B + Y) : (1 - a)) +
              (R + Y > 0 ? a * R / (R + Y) : 0.0);
    t.model_on_silhouette = B + Y > 0 ? Y / (B + Y) : 0.0;
    t.silhouette_covered = R + Y > 0 ? Y / (R + Y) : 0.0;
    t.e_edge = outline_points > 0 ? edge_sum / outline_points : e.tau;
  }
  t.cost = options_.a * t.e_sil + options_.b * t.e_edge;
  return t;
}

}  // namespace posestream::core
