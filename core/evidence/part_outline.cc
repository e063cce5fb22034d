#include "core/evidence/part_outline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace posestream::core {
namespace {

// std::hypot guards against overflow at many times the cost; pixels do not
// overflow.
double Length(double a, double b) { return std::sqrt(a * a + b * b); }

// An end cross-section as the camera sees it: the ellipse centre + cos t p +
// sin t q (px), p and q the projected semi-axes.
struct ProjectedSection {
  Eigen::Vector2d centre, p, q;

  // Half the ellipse's width across unit direction d (px).
  double Radius(const Eigen::Vector2d& d) const {
    return Length(d.dot(p), d.dot(q));
  }
};

// Where an ellipse reaches furthest along a direction d (any length).
struct Extreme {
  double a = 0, b = 0;  // d . p, d . q
  double h = 0;         // |d| times the half-width across d
  double reach = 0;     // d . centre + h: only compared along the same d

  Extreme(const ProjectedSection& s, const Eigen::Vector2d& d)
      : a(d.dot(s.p)),
        b(d.dot(s.q)),
        h(Length(a, b)),
        reach(d.dot(s.centre) + h) {}
  // The point, its offset from the centre scaled by `widen`.
  Eigen::Vector2d Point(const ProjectedSection& s, double widen) const {
    if (!(h > 0)) return s.centre;
    return s.centre + (widen / h) * (a * s.p + b * s.q);
  }
};

bool ProjectSection(const Camera& camera, const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& width_axis,
                    const Eigen::Vector3d& depth_axis, double width,
                    double depth, ProjectedSection* out) {
  const Eigen::Vector3d c = camera.WorldToCamera(centre);
  if (c.z() - std::max(width, depth) <= 1.0) return false;  // reaches behind
  Eigen::Matrix<double, 2, 3> jacobian;
  if (!camera.ProjectCameraPointWithJacobian(c, &out->centre, &jacobian))
    return false;
  out->p = jacobian * (width * width_axis);
  out->q = jacobian * (depth * depth_axis);
  return true;
}

// Points sampled on an arc make a polygon inscribed in it. Like the
// renderer's rings they are moved out to the arc's mean width: by a regular
// n-gon's factor pi / (n sin(pi / n)), n = 8 for a cap (four segments a half)
// and n = 10 for the ten directions used when there are no tangents.
const double kCapWiden =
    std::numbers::pi / (8 * std::sin(std::numbers::pi / 8));
const double kRoundWiden =
    std::numbers::pi / (10 * std::sin(std::numbers::pi / 10));

const std::array<Eigen::Vector2d, PartOutline::kMaxVertices>& Directions() {
  static const auto* directions = [] {
    auto* d = new std::array<Eigen::Vector2d, PartOutline::kMaxVertices>;
    for (int k = 0; k < PartOutline::kMaxVertices; ++k) {
      const double t = 2 * std::numbers::pi * k / PartOutline::kMaxVertices;
      (*d)[k] = Eigen::Vector2d(std::cos(t), std::sin(t));
    }
    return d;
  }();
  return *directions;
}

}  // namespace

int PartOutline::Trace(const PlacedPart& part, const Camera& camera,
                       double widen, cv::Point2f* vertices) {
  const Eigen::Matrix3d& rotation = camera.calibration().rotation;
  const Eigen::Vector3d width_axis = rotation * part.width_axis;
  const Eigen::Vector3d depth_axis = rotation * part.depth_axis;
  ProjectedSection start, end;
  if (!ProjectSection(camera, part.start, width_axis, depth_axis,
                      part.start_width * widen, part.start_depth * widen,
                      &start) ||
      !ProjectSection(camera, part.end, width_axis, depth_axis,
                      part.end_width * widen, part.end_depth * widen, &end)) {
    return 0;
  }
  // The hull of both ellipses reaches along d as far as the further of them.
  const auto outer = [&](const Eigen::Vector2d& d, double arc_widen) {
    const Extreme s(start, d), e(end, d);
    return s.reach >= e.reach ? s.Point(start, arc_widen)
                              : e.Point(end, arc_widen);
  };
  const auto extreme = [](const ProjectedSection& s, const Eigen::Vector2d& d) {
    return Extreme(s, d).Point(s, 1);
  };
  std::array<Eigen::Vector2d, kMaxVertices> v;
  int n = 0;
  const Eigen::Vector2d axis = end.centre - start.centre;
  const double length = axis.norm();
  const Eigen::Vector2d a = axis / std::max(length, 1e-12);
  const Eigen::Vector2d normal(-a.y(), a.x());
  // The lines touching circles of the ellipses' half-widths across the axis
  // lean towards the thinner end: their normals n have n . a = lean.
  const double lean =
      length > 1e-6 ? (start.Radius(normal) - end.Radius(normal)) / length : 1;
  if (std::abs(lean) < 0.98) {
    const double across = std::sqrt(1 - lean * lean);
    const Eigen::Vector2d plus = across * normal + lean * a;
    const Eigen::Vector2d minus = -across * normal + lean * a;
    // In angular order: the end's tangent point, its cap (unit vectors' sums
    // bisect the angles), its other tangent point, then the start's.
    v[n++] = extreme(end, minus);
    v[n++] = outer(minus + a, kCapWiden);
    v[n++] = outer(a, kCapWiden);
    v[n++] = outer(a + plus, kCapWiden);
    v[n++] = extreme(end, plus);
    v[n++] = extreme(start, plus);
    v[n++] = outer(plus - a, kCapWiden);
    v[n++] = outer(-a, kCapWiden);
    v[n++] = outer(-a + minus, kCapWiden);
    v[n++] = extreme(start, minus);
  } else {
    // Seen along its axis, or one end's ellipse around the other's.
    for (const Eigen::Vector2d& d : Directions())
      v[n++] = outer(d, kRoundWiden);
  }
  for (int i = 0; i < n; ++i) {
    if (!(std::abs(v[i].x()) <= 1e6 && std::abs(v[i].y()) <= 1e6)) return 0;
    vertices[i] =
        cv::Point2f(static_cast<float>(v[i].x()), static_cast<float>(v[i].y()));
  }
  return n;
}

}  // namespace posestream::core
