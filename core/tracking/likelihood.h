#ifndef POSESTREAM_CORE_TRACKING_LIKELIHOOD_H_
#define POSESTREAM_CORE_TRACKING_LIKELIHOOD_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/evidence/image_evidence.h"
#include "core/evidence/renderer.h"
#include "core/formats/pose_csv.h"
#include "core/geometry/body_model.h"
#include "core/geometry/camera.h"
#include "core/tracking/motion_model.h"

namespace posestream::core {

// The two layers of the paper's likelihood (Eq. 4): cheap criteria on projected
// joints, then the silhouette and edge costs of the rendered body model.
struct LikelihoodTerms {
  double e_sil = 1;   // Eq. 5, in [0, 1]
  double e_edge = 0;  // Eq. 8, mean truncated distance, px
  double cost = 0;    // a E_sil + b E_edge; the weight is exp(-cost)
  // Y / (B + Y): the share of the rendered body that lies on the silhouette,
  // and Y / (R + Y): the share of the silhouette the body covers (0 when there
  // is nothing to compare). The track's confidence is built from them.
  double model_on_silhouette = 0;
  double silhouette_covered = 0;
};

class Likelihood {
 public:
  struct Options {
    double a = 40;         // weight of E_sil
    double b = 0.5;        // weight of E_edge, per px
    double alpha = 0.5;    // Eq. 5's balance of model-only and image-only area
    int limb_samples = 5;  // points per limb segment for criterion I
    // Criterion I's tolerance: the share of its 8 * limb_samples points that
    // may lie outside the dilated silhouette (the paper: 0). Where clothes
    // match the background or something hides a limb, the true pose fails
    // the strict test.
    double limb_outside_share = 0;
    // How the renderer finds a part's outline. The tangents (session 18) make
    // the filter step 12 % cheaper than the hull of 8-point rings, at the same
    // accuracy with tangent_widen (docs/PERFORMANCE.md, session 18).
    BodyRenderer::Outline outline = BodyRenderer::Outline::kTangents;
    int ring_points = 8;  // renderer cross-section points (kRings)
    // kTangents draws the cross-sections this many times the model's. The
    // exact outline (1) tracked the tuning seed's standard walk 0.6 mm worse
    // than the 8-point rings (whose hull is 0.6-1.9 % larger than the
    // solid's); 1.05 tracks as they do (+0.13 mm over 36 paired runs). train
    // fits the model's width with the exact outline, in steps of 5 %
    // (docs/PERFORMANCE.md, session 18).
    double tangent_widen = 1.05;
    absl::Status Validate() const;
  };

  // `camera` is the full-resolution camera of the frames.
  static absl::StatusOr<std::unique_ptr<Likelihood>> Create(
      const Options& options, const Camera& camera, const BodyShape& shape,
      const JointBounds& bounds, double render_scale);

  // Projects world joints (mm) to full-resolution pixels; false if any is
  // behind the camera.
  bool ProjectJoints(const Joints& world, Joints2d* pixels) const;
  // The enabled criteria as the filter applies them: criterion II first,
  // with only the three joints it reads projected, then the other joints and
  // criterion I. The same answer as ProjectJoints (false if any joint is
  // behind the camera) followed by the enabled criteria.
  bool PassesCriteria(const Joints& world, const ImageEvidence& evidence,
                      bool limbs_inside, bool head_and_foot) const;
  // PassesCriteria in two stages, for a caller that builds the joints in
  // stages too. First criterion II, which reads (and projects into `pixels`)
  // only the head and the ankles of `world`.
  bool HeadAndFootPass(const Joints& world, const ImageEvidence& evidence,
                       Joints2d* pixels) const;
  // Then the rest: projects the other joints (and the head and the ankles
  // unless `head_and_foot_projected`), false if any is behind the camera, and
  // criterion I when `limbs_inside`.
  bool RestPasses(const Joints& world, const ImageEvidence& evidence,
                  bool limbs_inside, bool head_and_foot_projected,
                  Joints2d* pixels) const;
  // Criterion I: points along the projected upper and lower arms and legs lie
  // inside the dilated silhouette (all but limb_outside_share of them).
  bool LimbsInside(const Joints2d& pixels, const ImageEvidence& evidence) const;
  // Criterion II: the head's and the lower ankle's normalised y in the
  // silhouette's box lie within the learned bounds.
  bool HeadAndFootInBounds(const Joints2d& pixels,
                           const ImageEvidence& evidence) const;
  // Criterion II made soft, for judging an answer: 1 when the head and the
  // lower ankle lie within the learned bounds of the silhouette's box, falling
  // linearly to 0 at `margin` (box heights) outside. Depth errors along the
  // camera ray barely change the overlap but move the feet in the box; 0
  // without a silhouette.
  double HeadAndFootAgreement(const Joints2d& pixels,
                              const ImageEvidence& evidence,
                              double margin = 0.1) const;
  // Where the silhouette meets the floor (world mm, z = 0): the ray through
  // the bottom centre of its box. None when the box is cut by the frame's
  // bottom edge (the feet are not seen) or the ray misses the floor.
  std::optional<Eigen::Vector3d> SilhouetteFootOnFloor(
      const ImageEvidence& evidence) const;
  // In [0, 1]: whether a pose (world mm) stands as far from the camera as the
  // silhouette's foot point, the one depth cue of a single view. 1 while the
  // horizontal distance from the camera of the ankle lower in the image (the
  // foot that makes the box's bottom) is within free_mm of
  // the foot point's, then falling as a Gaussian of width scale_mm; 1 when
  // the foot point is unknown. The overlap terms cannot see an error along
  // the camera ray; this can (on the tuning seed's hard suite, 240-450 mm in
  // the median wrong frame, 80 mm for the truth).
  double FootPointAgreement(const Joints& world, const ImageEvidence& evidence,
                            double free_mm = 150,
                            double scale_mm = 300) const;
  // The bottom layer for a pose (world mm), drawing into the Likelihood's own
  // scratch image (not for concurrent calls).
  LikelihoodTerms Evaluate(const Joints& world,
                           const ImageEvidence& evidence) const;
  // The same with a caller's scratch image: safe to call from several threads
  // at once, one scratch per thread.
  LikelihoodTerms Evaluate(const Joints& world, const ImageEvidence& evidence,
                           RenderedBody* scratch) const;

  // Normalised y (0 top, 1 bottom) of the head and of the lower ankle in `box`.
  static void NormalisedHeadFoot(const Joints2d& pixels, const cv::Rect& box,
                                 double* head_y, double* foot_y);

  const Camera& camera() const { return camera_; }
  const Options& options() const { return options_; }

 private:
  // Joint j of `world` (mm) into pixels->col(j); false behind the camera.
  bool ProjectJoint(const Joints& world, int j, Joints2d* pixels) const;
  Likelihood(const Options& options, const Camera& camera,
             const BodyShape& shape, const JointBounds& bounds,
             double render_scale, std::unique_ptr<BodyRenderer> renderer);
  Options options_;
  Camera camera_;
  Camera small_camera_;
  BodyShape shape_;
  JointBounds bounds_;
  // Criterion I's positions along a segment, i / (limb_samples - 1): made
  // once, not divided out for every point of every candidate.
  std::vector<double> limb_fractions_;
  int allowed_outside_ = 0;  // criterion I's points that may miss
  std::unique_ptr<BodyRenderer> renderer_;
  mutable RenderedBody scratch_;  // for the single-threaded Evaluate
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_LIKELIHOOD_H_
