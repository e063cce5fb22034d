#include "core/geometry/camera.h"

#include <Eigen/Dense>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/support/text_file.h"

namespace posestream::core {
namespace {

constexpr int kCalNumbers = 22;
// Largest image side we accept in a calibration (px); far above any real
// camera.
constexpr int kMaxImageSide = 16384;

}  // namespace

absl::Status Calibration::Validate() const {
  const double scalars[] = {fx, fy, cx, cy, skew};
  for (double v : scalars) {
    if (!std::isfinite(v))
      return absl::InvalidArgumentError("calibration: non-finite intrinsic");
  }
  for (double v : distortion) {
    if (!std::isfinite(v))
      return absl::InvalidArgumentError("calibration: non-finite distortion");
  }
  if (!rotation.allFinite() || !translation.allFinite()) {
    return absl::InvalidArgumentError(
        "calibration: non-finite rotation or translation");
  }
  if (fx <= 0 || fy <= 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "calibration: focal lengths must be positive (fx=%g, fy=%g)", fx, fy));
  }
  if (width <= 0 || height <= 0 || width > kMaxImageSide ||
      height > kMaxImageSide) {
    return absl::InvalidArgumentError(
        absl::StrFormat("calibration: image size %dx%d outside 1..%d", width,
                        height, kMaxImageSide));
  }
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff();
  if (orthogonality > 1e-3 || std::abs(rotation.determinant() - 1.0) > 1e-3) {
    return absl::InvalidArgumentError(
        absl::StrFormat("calibration: rotation is not a rotation matrix (|R^T "
                        "R - I| = %g, det = %g)",
                        orthogonality, rotation.determinant()));
  }
  return absl::OkStatus();
}

absl::StatusOr<Calibration> ParseCal(const std::string& text) {
  std::vector<double> values;
  for (absl::string_view token :
       absl::StrSplit(text, absl::ByAnyChar(" \t\r\n"), absl::SkipEmpty())) {
    double v = 0;
    const auto [end, ec] =
        std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(".cal: number ", values.size() + 1,
                       " is not a number: '", token.substr(0, 32), "'"));
    }
    values.push_back(v);
    if (values.size() > kCalNumbers) break;
  }
  if (values.size() != kCalNumbers) {
    return absl::InvalidArgumentError(absl::StrCat(
        ".cal: expected ", kCalNumbers,
        " numbers (fx fy cx cy skew k1 k2 p1 p2 k3 R T), found ",
        values.size() > kCalNumbers ? "more" : absl::StrCat(values.size())));
  }
  Calibration cal;
  cal.fx = values[0];
  cal.fy = values[1];
  cal.cx = values[2];
  cal.cy = values[3];
  cal.skew = values[4];
  for (int i = 0; i < 5; ++i) cal.distortion[i] = values[5 + i];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cal.rotation(r, c) = values[10 + 3 * r + c];
  }
  for (int i = 0; i < 3; ++i) cal.translation[i] = values[19 + i];
  if (absl::Status s = cal.Validate(); !s.ok()) return s;
  return cal;
}

absl::StatusOr<Calibration> ReadCalFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadTextFile(path, 64 * 1024);
  if (!text.ok()) return text.status();
  absl::StatusOr<Calibration> cal = ParseCal(*text);
  if (!cal.ok()) {
    return absl::Status(cal.status().code(),
                        absl::StrCat(path, ": ", cal.status().message()));
  }
  return cal;
}

std::string FormatCal(const Calibration& cal) {
  std::string out;
  auto add = [&out](double v) { absl::StrAppendFormat(&out, "%.17g\n", v); };
  add(cal.fx);
  add(cal.fy);
  add(cal.cx);
  add(cal.cy);
  add(cal.skew);
  for (double v : cal.distortion) add(v);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) add(cal.rotation(r, c));
  }
  for (int i = 0; i < 3; ++i) add(cal.translation[i]);
  return out;
}

absl::Status WriteCalFile(const std::string& path, const Calibration& cal) {
  return WriteTextFile(path, FormatCal(cal));
}

absl::StatusOr<Camera> Camera::Create(const Calibration& cal) {
  if (absl::Status s = cal.Validate(); !s.ok()) return s;
  return Camera(cal);
}

Camera::Camera(const Calibration& cal)
    : cal_(cal),
      rotation_inverse_(cal.rotation.inverse()),
      centre_(-rotation_inverse_ * cal.translation) {}

std::optional<Eigen::Vector2d> Camera::Project(
    const Eigen::Vector3d& world) const {
  Eigen::Vector2d pixel;
  if (!ProjectCameraPoint(WorldToCamera(world), &pixel)) return std::nullopt;
  return pixel;
}

Eigen::Vector3d Camera::PixelToCameraRay(const Eigen::Vector2d& pixel) const {
  const auto& d = cal_.distortion;
  const double yd = (pixel.y() - cal_.cy) / cal_.fy;
  const double xd = (pixel.x() - cal_.cx) / cal_.fx - cal_.skew * yd;
  // Fixed-point inversion of the distortion; converges in a few steps for
  // lenses like HumanEva's inside the image.
  double x = xd, y = yd;
  for (int i = 0; i < 50; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
    const double dx = 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
    const double dy = d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
    const double nx = (xd - dx) / radial;
    const double ny = (yd - dy) / radial;
    const bool converged = std::abs(nx - x) < 1e-12 && std::abs(ny - y) < 1e-12;
    x = nx;
    y = ny;
    if (converged) break;
  }
  return Eigen::Vector3d(x, y, 1.0).normalized();
}

Eigen::Vector3d Camera::PixelToWorldRay(const Eigen::Vector2d& pixel) const {
  return (rotation_inverse_ * PixelToCameraRay(pixel)).normalized();
}

std::optional<Eigen::Vector3d> Camera::IntersectGround(
    const Eigen::Vector2d& pixel, double plane_z) const {
  const Eigen::Vector3d dir = PixelToWorldRay(pixel);
  if (std::abs(dir.z()) < 1e-12) return std::nullopt;
  const double t = (plane_z - centre_.z()) / dir.z();
  if (t <= 0) return std::nullopt;
  return centre_ + t * dir;
}

Camera Camera::Scaled(double scale) const {
  Calibration c = cal_;
  c.fx *= scale;
  c.fy *= scale;
  c.cx = scale * (c.cx + 0.5) - 0.5;
  c.cy = scale * (c.cy + 0.5) - 0.5;
  c.width = std::max(1, static_cast<int>(std::lround(cal_.width * scale)));
  c.height = std::max(1, static_cast<int>(std::lround(cal_.height * scale)));
  return Camera(c);
}

}  // namespace posestream::core
