#include "core/renderer.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"

namespace posestream::core {
namespace {

// Fills the pixels whose centres (integer coordinates, as in the projection)
// lie inside a convex polygon; returns the filled rows' bounding box. Unlike
// cv::fillConvexPoly, which also takes every pixel the boundary touches, this
// keeps areas unbiased, which matters at a quarter scale.
cv::Rect FillConvex(const std::vector<cv::Point2f>& hull, cv::Mat* mask) {
  float ymin = hull[0].y, ymax = hull[0].y;
  for (const cv::Point2f& p : hull) {
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const int y0 = std::max(0, static_cast<int>(std::ceil(ymin)));
  const int y1 = std::min(mask->rows - 1, static_cast<int>(std::floor(ymax)));
  int xmin = mask->cols, xmax = -1, rows_min = mask->rows, rows_max = -1;
  const std::size_t n = hull.size();
  for (int y = y0; y <= y1; ++y) {
    double left = 1e30, right = -1e30;
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2f& p = hull[i];
      const cv::Point2f& q = hull[(i + 1) % n];
      if ((p.y <= y && q.y >= y) || (q.y <= y && p.y >= y)) {
        double x;
        if (p.y == q.y) {
          left = std::min<double>(left, std::min(p.x, q.x));
          right = std::max<double>(right, std::max(p.x, q.x));
          continue;
        }
        x = p.x + (y - p.y) * static_cast<double>(q.x - p.x) / (q.y - p.y);
        left = std::min(left, x);
        right = std::max(right, x);
      }
    }
    const int xl = std::max(0, static_cast<int>(std::ceil(left)));
    const int xr =
        std::min(mask->cols - 1, static_cast<int>(std::floor(right)));
    if (xl > xr) continue;
    std::memset(mask->ptr<uint8_t>(y) + xl, 255, xr - xl + 1);
    xmin = std::min(xmin, xl);
    xmax = std::max(xmax, xr);
    rows_min = std::min(rows_min, y);
    rows_max = y;
  }
  if (xmax < 0) return cv::Rect();
  return cv::Rect(xmin, rows_min, xmax - xmin + 1, rows_max - rows_min + 1);
}

// Makes `canvas` an all-zero CV_8U image of `size`. A canvas reused from the
// previous render of the same size only needs its old bounds cleared, which saves
// clearing whole frames for every particle.
void ResetCanvas(cv::Size size, const cv::Rect& previous_bounds, cv::Mat* canvas) {
  if (canvas->size() == size && canvas->type() == CV_8U) {
    if (previous_bounds.area() > 0) (*canvas)(previous_bounds).setTo(0);
    return;
  }
  canvas->create(size, CV_8U);
  canvas->setTo(0);
}

void MarkOutline(const cv::Mat& mask, const cv::Rect& bounds,
                 cv::Mat* outline) {
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    const uint8_t* up = y > 0 ? mask.ptr<uint8_t>(y - 1) : nullptr;
    const uint8_t* down =
        y + 1 < mask.rows ? mask.ptr<uint8_t>(y + 1) : nullptr;
    uint8_t* out = outline->ptr<uint8_t>(y);
    for (int x = bounds.x; x < bounds.x + bounds.width; ++x) {
      if (!row[x]) continue;
      const bool edge = x == 0 || !row[x - 1] || x + 1 == mask.cols ||
                        !row[x + 1] || !up || !up[x] || !down || !down[x];
      if (edge) out[x] = 255;
    }
  }
}

}  // namespace

absl::Status BodyRenderer::Options::Validate() const {
  if (ring_points < 4 || ring_points > 256) {
    return absl::InvalidArgumentError(
        absl::StrCat("ring_points must be in 4..256, got ", ring_points));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<BodyRenderer>> BodyRenderer::Create(
    const Options& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<BodyRenderer>(new BodyRenderer(options));
}

BodyRenderer::BodyRenderer(const Options& options) : options_(options) {
  for (int i = 0; i < options.ring_points; ++i) {
    const double a = 2 * std::numbers::pi * i / options.ring_points;
    cos_.push_back(std::cos(a));
    sin_.push_back(std::sin(a));
  }
}

absl::Status BodyRenderer::Render(const Joints& world_joints,
                                  const BodyShape& shape, const Camera& camera,
                                  RenderedBody* out) const {
  const auto parts = PlaceBodyParts(world_joints, shape);
  return RenderParts(parts, camera, out);
}

absl::Status BodyRenderer::RenderParts(std::span<const PlacedPart> parts,
                                       const Camera& camera,
                                       RenderedBody* out) const {
  const cv::Size size(camera.width(), camera.height());
  const cv::Rect previous = out->bounds & cv::Rect(cv::Point(0, 0), size);
  ResetCanvas(size, previous, &out->mask);
  ResetCanvas(size, previous, &out->outline);
  const int n = options_.ring_points;
  std::vector<cv::Point2f> projected(2 * n);
  std::vector<cv::Point2f> hull;
  cv::Rect bounds;
  try {
    for (const PlacedPart& part : parts) {
      bool visible = true;
      for (int end = 0; end < 2 && visible; ++end) {
        const Eigen::Vector3d& c = end == 0 ? part.start : part.end;
        const double w = end == 0 ? part.start_width : part.end_width;
        const double d = end == 0 ? part.start_depth : part.end_depth;
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector3d p =
              c + w * cos_[i] * part.width_axis + d * sin_[i] * part.depth_axis;
          Eigen::Vector2d px;
          if (!camera.ProjectCameraPoint(camera.WorldToCamera(p), &px) ||
              std::abs(px.x()) > 1e6 || std::abs(px.y()) > 1e6) {
            visible = false;
            break;
          }
          projected[end * n + i] = cv::Point2f(static_cast<float>(px.x()),
                                               static_cast<float>(px.y()));
        }
      }
      if (!visible) continue;
      cv::convexHull(projected, hull);
      const cv::Rect r = FillConvex(hull, &out->mask);
      if (r.area() > 0) bounds = bounds.area() == 0 ? r : (bounds | r);
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(absl::StrCat("render failed: ", e.what()));
  }
  out->bounds = bounds;
  MarkOutline(out->mask, out->bounds, &out->outline);
  return absl::OkStatus();
}

}  // namespace posestream::core
