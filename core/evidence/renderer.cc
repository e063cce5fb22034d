#include "core/evidence/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/evidence/part_outline.h"

namespace posestream::core {
namespace {

bool XThenY(const cv::Point2f& a, const cv::Point2f& b) {
  return a.x < b.x || (a.x == b.x && a.y < b.y);
}

// Puts a few points in XThenY order by insertion. std::sort does the same for
// 16 points but moves each run with a call to memmove; points that compare
// equal are equal, so the order is the same.
void SortXThenY(cv::Point2f* points, int n) {
  for (int i = 1; i < n; ++i) {
    const cv::Point2f p = points[i];
    int j = i;
    for (; j > 0 && XThenY(p, points[j - 1]); --j) points[j] = points[j - 1];
    points[j] = p;
  }
}

// Convex hull of `n` points already in XThenY order by Andrew's monotone
// chain, counter-clockwise in image coordinates, into `hull` (room for n + 1);
// returns its size. No allocation: this runs ten times per particle.
int ConvexHull(const cv::Point2f* points, int n, cv::Point2f* hull) {
  const auto cross = [](const cv::Point2f& o, const cv::Point2f& a,
                        const cv::Point2f& b) {
    return static_cast<double>(a.x - o.x) * (b.y - o.y) -
           static_cast<double>(a.y - o.y) * (b.x - o.x);
  };
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  return std::max(1, k - 1);  // the last point repeats the first
}

// Fills the pixels whose centres (integer coordinates, as in the projection)
// lie inside a convex polygon; returns the filled rows' bounding box. Unlike
// cv::fillConvexPoly, which also takes every pixel the boundary touches, this
// keeps areas unbiased, which matters at a quarter scale. Each edge is walked
// once over its rows, widening that row's span.
cv::Rect FillConvex(const cv::Point2f* hull, int n, BitMask* mask,
                    std::vector<double>* left, std::vector<double>* right) {
  const int rows = mask->size().height, cols = mask->size().width;
  float ymin = hull[0].y, ymax = hull[0].y;
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, hull[i].y);
    ymax = std::max(ymax, hull[i].y);
  }
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin)));
  const int y1 = std::min(rows - 1, static_cast<int>(std::floor(ymax)));
  if (y0 > y1) return cv::Rect();
  left->assign(y1 - y0 + 1, 1e30);
  right->assign(y1 - y0 + 1, -1e30);
  for (int i = 0; i < n; ++i) {
    const cv::Point2f& p = hull[i];
    const cv::Point2f& q = hull[i + 1 < n ? i + 1 : 0];  // no division
    const int ya =
        std::max(y0, static_cast<int>(std::ceil(std::min(p.y, q.y))));
    const int yb =
        std::min(y1, static_cast<int>(std::floor(std::max(p.y, q.y))));
    if (p.y == q.y) {
      for (int y = ya; y <= yb; ++y) {
        double& l = (*left)[y - y0];
        double& r = (*right)[y - y0];
        l = std::min<double>(l, std::min(p.x, q.x));
        r = std::max<double>(r, std::max(p.x, q.x));
      }
      continue;
    }
    // One division per edge, not per row.
    const double slope = static_cast<double>(q.x - p.x) / (q.y - p.y);
    for (int y = ya; y <= yb; ++y) {
      double& l = (*left)[y - y0];
      double& r = (*right)[y - y0];
      const double x = p.x + (y - p.y) * slope;
      l = std::min(l, x);
      r = std::max(r, x);
    }
  }
  int xmin = cols, xmax = -1, rows_min = rows, rows_max = -1;
  for (int y = y0; y <= y1; ++y) {
    const int xl = std::max(0, static_cast<int>(std::ceil((*left)[y - y0])));
    const int xr =
        std::min(cols - 1, static_cast<int>(std::floor((*right)[y - y0])));
    if (xl > xr) continue;
    mask->SetSpan(y, xl, xr);
    xmin = std::min(xmin, xl);
    xmax = std::max(xmax, xr);
    rows_min = std::min(rows_min, y);
    rows_max = y;
  }
  if (xmax < 0) return cv::Rect();
  return cv::Rect(xmin, rows_min, xmax - xmin + 1, rows_max - rows_min + 1);
}

// Makes `canvas` an all-zero mask of `size`. A canvas reused from the
// previous render of the same size only needs its old bounds cleared, which
// saves clearing whole frames for every particle.
void ResetCanvas(cv::Size size, const cv::Rect& previous_bounds,
                 BitMask* canvas) {
  if (canvas->size() == size) {
    canvas->ClearBox(previous_bounds);
    return;
  }
  *canvas = BitMask(size);
}

}  // namespace

absl::Status BodyRenderer::Options::Validate() const {
  if (!(tangent_widen >= 0.5 && tangent_widen <= 2)) {
    return absl::InvalidArgumentError(
        absl::StrCat("tangent_widen must be in [0.5, 2], got ", tangent_widen));
  }
  if (ring_points < 4 || ring_points > kMaxRingPoints) {
    return absl::InvalidArgumentError(absl::StrCat(
        "ring_points must be in 4..", kMaxRingPoints, ", got ", ring_points));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<BodyRenderer>> BodyRenderer::Create(
    const Options& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<BodyRenderer>(new BodyRenderer(options));
}

BodyRenderer::BodyRenderer(const Options& options) : options_(options) {
  // A regular n-gon inscribed in a circle is narrower than the circle: its
  // mean width is 2 r (n / pi) sin(pi / n). Widening its radius by the inverse
  // gives a silhouette as wide as the solid's on average over the view angle
  // (2.6 % wider at 8 points, 1.2 % at 12), so few points stay unbiased.
  const int n = options.ring_points;
  const double widen = std::numbers::pi / (n * std::sin(std::numbers::pi / n));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    cos_.push_back(widen * std::cos(a));
    sin_.push_back(widen * std::sin(a));
  }
}

absl::Status BodyRenderer::Render(const Joints& world_joints,
                                  const BodyShape& shape, const Camera& camera,
                                  RenderedBody* out) const {
  const auto parts = PlaceBodyParts(world_joints, shape);
  return RenderParts(parts, camera, out);
}

int BodyRenderer::RingOutline(const PlacedPart& part, const Camera& camera,
                              cv::Point2f* rings, cv::Point2f* hull) const {
  const int n = options_.ring_points;
  const Eigen::Matrix3d& rotation = camera.calibration().rotation;
  // The ring is placed in the camera frame once per end: a point is then
  // centre + cos * width axis + sin * depth axis, without a rotation each.
  const Eigen::Vector3d width_axis = rotation * part.width_axis;
  const Eigen::Vector3d depth_axis = rotation * part.depth_axis;
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector3d centre =
        camera.WorldToCamera(end == 0 ? part.start : part.end);
    const Eigen::Vector3d w =
        (end == 0 ? part.start_width : part.end_width) * width_axis;
    const Eigen::Vector3d d =
        (end == 0 ? part.start_depth : part.end_depth) * depth_axis;
    // Coordinates as arrays, computed as Eigen would compute
    // centre + cos * w + sin * d, so that the loops vectorise.
    std::array<double, kMaxRingPoints> x, y, z, u, v;
    for (int i = 0; i < n; ++i) {
      x[i] = centre.x() + cos_[i] * w.x() + sin_[i] * d.x();
      y[i] = centre.y() + cos_[i] * w.y() + sin_[i] * d.y();
      z[i] = centre.z() + cos_[i] * w.z() + sin_[i] * d.z();
    }
    if (!camera.ProjectCameraPoints(n, x.data(), y.data(), z.data(), u.data(),
                                    v.data())) {
      return 0;
    }
    bool visible = true;
    for (int i = 0; i < n; ++i) {
      visible &= !(std::abs(u[i]) > 1e6 || std::abs(v[i]) > 1e6);
      rings[end * n + i] =
          cv::Point2f(static_cast<float>(u[i]), static_cast<float>(v[i]));
    }
    if (!visible) return 0;
  }
  SortXThenY(rings, 2 * n);
  return ConvexHull(rings, 2 * n, hull);
}

absl::Status BodyRenderer::RenderParts(std::span<const PlacedPart> parts,
                                       const Camera& camera,
                                       RenderedBody* out) const {
  const cv::Size size(camera.width(), camera.height());
  const cv::Rect previous = out->bounds & cv::Rect(cv::Point(0, 0), size);
  ResetCanvas(size, previous, &out->mask);
  if (options_.mark_outline) ResetCanvas(size, previous, &out->outline);
  // Kept in `out`: arrays of points here would be zeroed for every render.
  const bool tangents = options_.outline == Outline::kTangents;
  const std::size_t ring_room =
      2 * static_cast<std::size_t>(options_.ring_points);
  const std::size_t room = tangents ? PartOutline::kMaxVertices : ring_room + 1;
  if (out->hull.size() < room) out->hull.resize(room);
  if (!tangents && out->rings.size() < ring_room) out->rings.resize(ring_room);
  cv::Point2f* hull = out->hull.data();
  cv::Rect bounds;
  for (const PlacedPart& part : parts) {
    const int count =
        tangents
            ? PartOutline::Trace(part, camera, options_.tangent_widen, hull)
            : RingOutline(part, camera, out->rings.data(), hull);
    if (count == 0) continue;  // behind the camera or off any image
    const cv::Rect r =
        FillConvex(hull, count, &out->mask, &out->span_left, &out->span_right);
    if (r.area() > 0) bounds = bounds.area() == 0 ? r : (bounds | r);
  }
  out->bounds = bounds;
  if (options_.mark_outline) MarkOutline(out->mask, out->bounds, &out->outline);
  return absl::OkStatus();
}

}  // namespace posestream::core
