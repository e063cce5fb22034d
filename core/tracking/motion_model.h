#ifndef POSESTREAM_CORE_TRACKING_MOTION_MODEL_H_
#define POSESTREAM_CORE_TRACKING_MOTION_MODEL_H_

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/formats/pose_csv.h"
#include "core/geometry/body_model.h"
#include "core/geometry/pose.h"

namespace posestream::core {

// Per-frame dynamics of the state (DESIGN §4), learned from training motion.
// Units: mm and rad per frame (velocities) or per frame² (accelerations).
struct Dynamics {
  double sigma_rx = 0, sigma_ry = 0;  // acceleration of the pelvis, mm/frame²
  double sigma_rz = 0;                // velocity of the pelvis height, mm/frame
  double mu_ox = 0,
         sigma_ox = 0;  // body tilt about x, rad (values, not changes)
  double mu_oy = 0, sigma_oy = 0;  // body tilt about y, rad
  double mu_oz = 0, sigma_oz = 0;  // heading velocity, rad/frame
  Eigen::VectorXd sigma_g;         // acceleration of each PCA coefficient
  // For starting a filter from a single pose: the typical horizontal speed
  // (mm/frame), each coefficient's RMS velocity, and the median pelvis height
  // (mm).
  double speed = 0;
  Eigen::VectorXd g_velocity;
  double pelvis_height = 0;
  // The pelvis height's training range (mm): r_z is a random walk (paper Eq.
  // 21) but a walker's pelvis stays within a few centimetres of it, so
  // predictions are clamped.
  double pelvis_height_min = 0, pelvis_height_max = 0;
  // A walker faces where they go: the direction of travel on the floor (over
  // half a second, so the sway of each step averages out) minus the heading
  // o_z, as a circular mean (rad), and how well the two agree: the mean
  // resultant length in [0, 1] (1: always the same offset; 0: unknown or
  // unrelated, as in models trained before this was learned).
  double travel_heading_offset = 0;
  double travel_heading_agreement = 0;
};

// Criterion II's learned limits (paper Eq. 3): the head's and the lower ankle's
// y in the silhouette's bounding box normalised to [0, 1] (0 at the top).
struct JointBounds {
  double head_min = 0, head_max = 0.2;
  double foot_min = 0.8, foot_max = 1.0;
  std::string source;  // how they were learned, for people reading the model
};

// The motion model of one activity: PCA pose space, bounds, dynamics, body
// shape, criterion II bounds, and a subsample of training poses.
struct MotionModel {
  Eigen::VectorXd mean;         // v0: 42 body-frame coordinates, mm
  Eigen::MatrixXd basis;        // V: 42 x d, orthonormal columns
  Eigen::VectorXd eigenvalues;  // λ_1..λ_d, mm², descending
  Eigen::VectorXd g_bound;      // |g_m| <= 3 sqrt(λ_m)
  Dynamics dynamics;
  BodyShape shape;
  JointBounds joint_bounds;
  Eigen::MatrixXd sample_g;       // d x S: training poses in the PCA space
  Eigen::Matrix2Xd sample_tilt;   // 2 x S: their (ox, oy), rad
  // The largest PelvisOffsetFromFeet of the training poses (mm): how far a
  // walker's pelvis may stand off their feet. 0 in models trained before it
  // was learned, whose filters do without the test.
  double max_pelvis_offset_mm = 0;
  double explained_variance = 0;  // fraction kept by the d components
  // How the model was trained, in words (the motion files, whether images
  // were used, repairs); empty in files written before it was recorded.
  std::string training;

  // Criterion II's bounds and the body shape were fitted to training videos.
  // Without them the model keeps default bounds and an unfitted shape, and
  // tracks far worse (232 mm against 35 mm on an unseen walk).
  bool LearnedFromImages() const;

  int dims() const { return static_cast<int>(basis.cols()); }
  // v0 + V g, as 14 body-frame joints (mm).
  LocalJoints Reconstruct(Eigen::Ref<const Eigen::VectorXd> g) const;
  // One joint (not the pelvis) of Reconstruct(g), body frame mm, bit for bit
  // the same as its column there, for three of the 42 rows' cost.
  Eigen::Vector3d ReconstructJoint(Eigen::Ref<const Eigen::VectorXd> g,
                                   int joint) const;
  // V^T (p - v0): the PCA coefficients of body-frame joints.
  Eigen::VectorXd Coefficients(const LocalJoints& local) const;
  // Clamps every coefficient into its bounds.
  void Clamp(Eigen::VectorXd* g) const;
  // Consistent sizes, finite numbers, positive spreads.
  absl::Status Validate() const;
};

struct TrainOptions {
  double variance_to_keep = 0.95;  // d is the smallest that keeps this fraction
  int max_dims = 20;
  // When > 0, exactly this many components, whatever variance they keep: the
  // count that tracks best is not the one a variance rule picks.
  int components = 0;
  int max_samples = 300;  // training poses kept for initialisation
  absl::Status Validate() const;
};

// Trains from pose sequences (world mm) of one activity; dynamics use only
// gap-free runs. Criterion II bounds are left at model-derived defaults (see
// criteria.h).
absl::StatusOr<MotionModel> TrainMotionModel(
    const std::vector<PoseSequence>& sequences,
    const TrainOptions& options = {});

// A versioned text file: a magic line with the version, named sections, and a
// final FNV-1a checksum of everything before it.
std::string SerializeMotionModel(const MotionModel& model);
absl::StatusOr<MotionModel> ParseMotionModel(const std::string& text);
absl::Status SaveMotionModel(const std::string& path, const MotionModel& model);
absl::StatusOr<MotionModel> LoadMotionModel(const std::string& path,
                                            std::size_t max_bytes = 64u << 20);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_MOTION_MODEL_H_
