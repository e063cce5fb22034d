#ifndef POSESTREAM_CORE_GEOMETRY_CAMERA_H_
#define POSESTREAM_CORE_GEOMETRY_CAMERA_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace posestream::core {

// A HumanEva-I calibration (DESIGN §3): pinhole intrinsics with skew and Brown
// distortion, and the world-to-camera rigid motion Xc = R X + T (mm).
struct Calibration {
  double fx = 0, fy = 0;  // focal lengths, px
  double cx = 0, cy = 0;  // principal point, px
  double skew = 0;        // dimensionless, as in the .cal file
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};      // k1 k2 p1 p2 k3
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world -> camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // mm, camera frame
  int width = 640, height = 480;                           // px

  // Finite values, positive focal lengths and image size, orthonormal rotation.
  absl::Status Validate() const;

  bool operator==(const Calibration&) const = default;
};

// Parses the 22 whitespace-separated numbers of a .cal file
// (fx fy cx cy skew k1 k2 p1 p2 k3 R11..R33 Tx Ty Tz). The image size is not in
// the file and is set to 640x480 (HumanEva-I).
absl::StatusOr<Calibration> ParseCal(const std::string& text);
absl::StatusOr<Calibration> ReadCalFile(const std::string& path);
// Writes every number with enough digits that ReadCalFile returns it
// bit-exactly.
std::string FormatCal(const Calibration& cal);
absl::Status WriteCalFile(const std::string& path, const Calibration& cal);

// Projection through a validated calibration.
class Camera {
 public:
  // Refuses an invalid calibration.
  static absl::StatusOr<Camera> Create(const Calibration& cal);

  const Calibration& calibration() const { return cal_; }
  int width() const { return cal_.width; }
  int height() const { return cal_.height; }
  // Camera centre in world mm.
  const Eigen::Vector3d& centre() const { return centre_; }

  // World mm -> camera frame mm.
  Eigen::Vector3d WorldToCamera(const Eigen::Vector3d& world) const {
    return cal_.rotation * world + cal_.translation;
  }
  // Depth Zc (mm) of a world point along the optical axis.
  double Depth(const Eigen::Vector3d& world) const {
    return cal_.rotation.row(2).dot(world) + cal_.translation.z();
  }
  // Distorted pixel (px) of a camera-frame point; false when it is not in front
  // of the camera (Zc <= 1 mm).
  bool ProjectCameraPoint(const Eigen::Vector3d& cam,
                          Eigen::Vector2d* pixel) const;
  // The same for n camera-frame points given as coordinate arrays (mm), into
  // u and v (px); false when any is not in front of the camera. Laid out so
  // that the compiler vectorises it; the renderer projects its rings this way.
  bool ProjectCameraPoints(int n, const double* x, const double* y,
                           const double* z, double* u, double* v) const;
  // Distorted pixel (px) of a world point (mm); nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& world) const;
  // ProjectCameraPoint and its derivative at `cam`: d pixel / d cam (px per
  // mm), so that a point cam + delta near it projects to about
  // pixel + jacobian * delta.
  bool ProjectCameraPointWithJacobian(
      const Eigen::Vector3d& cam, Eigen::Vector2d* pixel,
      Eigen::Matrix<double, 2, 3>* jacobian) const;

  // Unit direction (camera frame) of the ray through a distorted pixel (px);
  // the distortion is inverted iteratively.
  Eigen::Vector3d PixelToCameraRay(const Eigen::Vector2d& pixel) const;
  // The same ray's direction in the world frame (unit).
  Eigen::Vector3d PixelToWorldRay(const Eigen::Vector2d& pixel) const;
  // World point (mm) where the ray through `pixel` meets the horizontal plane
  // z = plane_z (world mm); nullopt when it meets it behind the camera or
  // never.
  std::optional<Eigen::Vector3d> IntersectGround(const Eigen::Vector2d& pixel,
                                                 double plane_z = 0.0) const;

  // The same camera for an image resampled by `scale` (e.g. 0.25 for 160x120
  // from 640x480); pixel centres map as u' = scale (u + 0.5) - 0.5.
  Camera Scaled(double scale) const;

 private:
  explicit Camera(const Calibration& cal);
  Calibration cal_;
  // The exact inverse of R: a .cal rotation printed to 6 decimals is not quite
  // orthonormal, and R^T would then move rays off their pixels.
  Eigen::Matrix3d rotation_inverse_;
  Eigen::Vector3d centre_;
};

// Distorted pixel (px) of the normalised image point (x, y) = (Xc/Zc, Yc/Zc).
inline void DistortAndProject(const Calibration& cal, double x, double y,
                              double* u, double* v) {
  const auto& d = cal.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
  *u = cal.fx * (xd + cal.skew * yd) + cal.cx;
  *v = cal.fy * yd + cal.cy;
}

// Inline: the criteria project every particle's joints.
inline bool Camera::ProjectCameraPoint(const Eigen::Vector3d& cam,
                                       Eigen::Vector2d* pixel) const {
  if (cam.z() <= 1.0) return false;
  DistortAndProject(cal_, cam.x() / cam.z(), cam.y() / cam.z(), &pixel->x(),
                    &pixel->y());
  return true;
}

inline bool Camera::ProjectCameraPoints(int n, const double* x, const double* y,
                                        const double* z, double* u,
                                        double* v) const {
  bool in_front = true;
  for (int i = 0; i < n; ++i) in_front &= z[i] > 1.0;
  if (!in_front) return false;
  for (int i = 0; i < n; ++i) {
    const double inverse_depth = 1.0 / z[i];  // one division, not two
    DistortAndProject(cal_, x[i] * inverse_depth, y[i] * inverse_depth, &u[i],
                      &v[i]);
  }
  return true;
}

// Inline: the renderer takes one for each end of every body part.
inline bool Camera::ProjectCameraPointWithJacobian(
    const Eigen::Vector3d& cam, Eigen::Vector2d* pixel,
    Eigen::Matrix<double, 2, 3>* jacobian) const {
  if (!ProjectCameraPoint(cam, pixel)) return false;
  const auto& d = cal_.distortion;
  const double inverse_depth = 1 / cam.z();
  const double x = cam.x() * inverse_depth, y = cam.y() * inverse_depth;
  const double r2 = x * x + y * y;
  const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const double radial_dr2 = d[0] + 2 * d[1] * r2 + 3 * d[4] * r2 * r2;
  // d (xd, yd) / d (x, y) of DistortAndProject's Brown model.
  const double xx =
      radial + 2 * x * x * radial_dr2 + 2 * d[2] * y + 6 * d[3] * x;
  const double xy = 2 * x * y * radial_dr2 + 2 * d[2] * x + 2 * d[3] * y;
  const double yy =
      radial + 2 * y * y * radial_dr2 + 6 * d[2] * y + 2 * d[3] * x;
  // Then the intrinsics: d pixel / d (x, y).
  const double ux = cal_.fx * (xx + cal_.skew * xy);
  const double uy = cal_.fx * (xy + cal_.skew * yy);
  const double vx = cal_.fy * xy, vy = cal_.fy * yy;
  // And the perspective division: d (x, y) / d cam.
  *jacobian << ux * inverse_depth, uy * inverse_depth,
      -(ux * x + uy * y) * inverse_depth, vx * inverse_depth,
      vy * inverse_depth, -(vx * x + vy * y) * inverse_depth;
  return true;
}

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_GEOMETRY_CAMERA_H_
