#include "core/evidence/image_evidence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/evidence/chamfer_distance.h"

namespace posestream::core {
cv::Mat DistanceAtRenderScale(const cv::Mat& distance, const cv::Rect& where,
                              cv::Size frame, double scale, float outside) {
  const cv::Size small(static_cast<int>(std::lround(frame.width * scale)),
                       static_cast<int>(std::lround(frame.height * scale)));
  cv::Mat out(small, CV_32F, cv::Scalar(outside));
  const double inv = 1.0 / scale;
  const auto full_index = [inv](int i, int size) {
    return std::clamp(static_cast<int>(std::lround((i + 0.5) * inv - 0.5)), 0,
                      size - 1);
  };
  std::vector<int> columns;  // small x -> column of `distance`, or -1
  columns.reserve(small.width);
  for (int x = 0; x < small.width; ++x) {
    const int u = full_index(x, frame.width) - where.x;
    columns.push_back(u >= 0 && u < where.width ? u : -1);
  }
  for (int y = 0; y < small.height; ++y) {
    const int v = full_index(y, frame.height) - where.y;
    if (v < 0 || v >= where.height) continue;
    const float* src = distance.ptr<float>(v);
    float* dst = out.ptr<float>(y);
    for (int x = 0; x < small.width; ++x) {
      if (columns[x] >= 0) dst[x] = src[columns[x]];
    }
  }
  return out;
}

cv::Mat DistanceAtRenderScale(const cv::Mat& full, double scale) {
  return DistanceAtRenderScale(full, cv::Rect(cv::Point(), full.size()),
                               full.size(), scale, 0.0f);
}

namespace {

// The silhouette at the render grid: its INTER_AREA resize, thresholded at
// half. The mask is zero outside `bounds`; when the grid is the frame divided
// by a whole k, each reduced pixel is the mean of its own k x k block, so only
// the blocks covering `bounds` are resized.
cv::Mat SilhouetteAtRenderScale(const cv::Mat& silhouette,
                                const cv::Rect& bounds, cv::Size small) {
  cv::Mat resized = cv::Mat::zeros(small, CV_8U);
  if (bounds.area() <= 0) return resized;
  const int k = silhouette.cols / std::max(1, small.width);
  if (small.width * k != silhouette.cols ||
      small.height * k != silhouette.rows) {
    cv::resize(silhouette, resized, small, 0, 0, cv::INTER_AREA);
  } else {
    const int x0 = bounds.x / k, y0 = bounds.y / k;
    const int x1 = (bounds.x + bounds.width + k - 1) / k;
    const int y1 = (bounds.y + bounds.height + k - 1) / k;
    const cv::Rect blocks(x0, y0, x1 - x0, y1 - y0);
    cv::Mat part = resized(blocks);
    cv::resize(silhouette(cv::Rect(blocks.x * k, blocks.y * k, blocks.width * k,
                                   blocks.height * k)),
               part, blocks.size(), 0, 0, cv::INTER_AREA);
  }
  cv::threshold(resized, resized, 127, 255, cv::THRESH_BINARY);
  return resized;
}

// The side (odd; 0 or 1 for none) on a grid `reduction` times coarser of a
// kernel `side` frame px wide: its radius is rounded down, so that it never
// reaches further than in the frame. (Rounding the dilation's 2.5 grid px up
// to 3 loosened criterion I, and lost C1 of the tuning seed in 6 of 12 runs.)
int KernelOnGrid(int side, int reduction) {
  if (side <= 1) return side;
  return 2 * ((side - 1) / 2 / reduction) + 1;
}

}  // namespace

cv::Mat ReduceFrame(const cv::Mat& frame, int reduction) {
  if (reduction == 1) return frame;
  cv::Mat reduced;
  cv::resize(frame, reduced,
             cv::Size(frame.cols / reduction, frame.rows / reduction), 0, 0,
             cv::INTER_AREA);
  return reduced;
}

BackgroundModel::Options EvidenceExtractor::Options::GridBackground() const {
  BackgroundModel::Options grid = background;
  const int k = std::max(1, reduction);
  grid.open_size = KernelOnGrid(background.open_size, k);
  grid.close_size = KernelOnGrid(background.close_size, k);
  grid.min_area = background.min_area / (k * k);
  grid.search_margin_px = (background.search_margin_px + k - 1) / k;
  return grid;
}

absl::Status EvidenceExtractor::Options::Validate() const {
  if (!(render_scale > 0.05 && render_scale <= 1))
    return absl::InvalidArgumentError("render_scale must be in (0.05, 1]");
  if (reduction != 1 && reduction != 2 && reduction != 4)
    return absl::InvalidArgumentError("reduction must be 1, 2 or 4");
  if (render_scale * reduction > 1)
    return absl::InvalidArgumentError(
        "render_scale times reduction must be at most 1 (the render grid "
        "cannot be finer than the evidence grid)");
  if (dilation_px < 0 || dilation_px > 50)
    return absl::InvalidArgumentError("dilation_px must be in 0..50");
  if (!(canny_low > 0 && canny_high >= canny_low))
    return absl::InvalidArgumentError(
        "Canny thresholds must be 0 < low <= high");
  if (!(tau_px > 0 && tau_px <= 200))
    return absl::InvalidArgumentError("tau_px must be in (0, 200]");
  if (roi_margin_px < 0 || roi_margin_px > 500)
    return absl::InvalidArgumentError("roi_margin_px must be in 0..500");
  return background.Validate();
}

absl::StatusOr<std::unique_ptr<BackgroundModel>>
EvidenceExtractor::LearnBackground(const Options& options,
                                   const std::vector<cv::Mat>& background_frames,
                                   cv::Size frame) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const cv::Size grid = options.GridSize(frame);
  std::vector<cv::Mat> on_grid;
  on_grid.reserve(background_frames.size());
  for (std::size_t i = 0; i < background_frames.size(); ++i) {
    const cv::Mat& f = background_frames[i];
    if (f.size() == grid) {
      on_grid.push_back(f);
    } else if (f.size() == frame) {
      on_grid.push_back(ReduceFrame(f, options.reduction));
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "background frame ", i, " is ", f.cols, "x", f.rows, ", the frames are ",
          frame.width, "x", frame.height, " (evidence grid ", grid.width, "x",
          grid.height, ")"));
    }
  }
  return BackgroundModel::Create(options.GridBackground(), on_grid);
}

absl::StatusOr<std::unique_ptr<EvidenceExtractor>> EvidenceExtractor::Create(
    const Options& options, const std::vector<cv::Mat>& background_frames) {
  absl::StatusOr<std::unique_ptr<BackgroundModel>> bg = LearnBackground(
      options, background_frames,
      background_frames.empty() ? cv::Size() : background_frames[0].size());
  if (!bg.ok()) return bg.status();
  return Create(options, std::move(*bg));
}

absl::StatusOr<std::unique_ptr<EvidenceExtractor>> EvidenceExtractor::Create(
    const Options& options, std::unique_ptr<BackgroundModel> background) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (!background) return absl::InvalidArgumentError("no background model");
  return std::unique_ptr<EvidenceExtractor>(
      new EvidenceExtractor(options, std::move(background)));
}

EvidenceExtractor::EvidenceExtractor(
    const Options& options, std::unique_ptr<BackgroundModel> background)
    : options_(options), background_(std::move(background)) {
  const int side = KernelOnGrid(2 * options.dilation_px + 1, options.reduction);
  dilate_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {side, side});
}

absl::StatusOr<ImageEvidence> EvidenceExtractor::Extract(
    const cv::Mat& frame, const cv::Rect& near, int person_height_px) const {
  const int k = options_.reduction;
  const cv::Size grid_size = background_->size();
  if (frame.size() != grid_size &&
      frame.size() != cv::Size(grid_size.width * k, grid_size.height * k)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame is ", frame.cols, "x", frame.rows, "; the background is ",
        grid_size.width * k, "x", grid_size.height * k, " (evidence grid ",
        grid_size.width, "x", grid_size.height, ")"));
  }
  const cv::Mat grid =
      frame.size() == grid_size ? frame : ReduceFrame(frame, k);
  // The previous box in whole grid px around it.
  cv::Rect near_grid;
  if (near.area() > 0) {
    const int x0 = near.x / k, y0 = near.y / k;
    near_grid = cv::Rect(x0, y0, (near.br().x + k - 1) / k - x0,
                         (near.br().y + k - 1) / k - y0);
  }
  absl::StatusOr<Silhouette> sil =
      background_->Extract(grid, near_grid, std::max(0, person_height_px) / k);
  if (!sil.ok()) return sil.status();
  ImageEvidence e;
  e.scale = options_.render_scale;
  e.tau = options_.tau_px;
  e.reduction = k;
  e.silhouette = std::move(sil->mask);
  const cv::Rect grid_bounds = sil->bounds;
  e.bounds = cv::Rect(grid_bounds.x * k, grid_bounds.y * k,
                      grid_bounds.width * k, grid_bounds.height * k);
  e.has_person = sil->area > 0;
  e.person_height_px = std::max(0, person_height_px);
  if (e.has_person) {
    e.person_height_px = std::max(
        e.bounds.height,
        static_cast<int>(kPersonHeightShrink * e.person_height_px));
  }
  const cv::Size small(
      static_cast<int>(std::lround(grid_size.width * k * e.scale)),
      static_cast<int>(std::lround(grid_size.height * k * e.scale)));
  const cv::Rect whole(0, 0, grid_size.width, grid_size.height);
  try {
    // Dilation only reaches the kernel's radius beyond the silhouette's box.
    e.dilated = cv::Mat::zeros(grid_size, CV_8U);
    if (e.has_person) {
      const int d = dilate_kernel_.cols / 2 + 1;
      const cv::Rect grown =
          cv::Rect(grid_bounds.x - d, grid_bounds.y - d,
                   grid_bounds.width + 2 * d, grid_bounds.height + 2 * d) &
          whole;
      cv::Mat part = e.dilated(grown);
      cv::dilate(e.silhouette(grown), part, dilate_kernel_);
    }
    e.small_silhouette = BitMask::FromMat(
        SilhouetteAtRenderScale(e.silhouette, grid_bounds, small));
    e.small_area = static_cast<int>(e.small_silhouette.Count());
    if (e.has_person) {
      const int m = (options_.roi_margin_px + k - 1) / k;
      e.roi = cv::Rect(grid_bounds.x - m, grid_bounds.y - m,
                       grid_bounds.width + 2 * m, grid_bounds.height + 2 * m) &
              whole;
      cv::Mat grey, edges;
      cv::cvtColor(grid(e.roi), grey, cv::COLOR_BGR2GRAY);
      cv::Canny(grey, edges, options_.canny_low, options_.canny_high);
      // Edges of the background are suppressed by the dilated silhouette (paper
      // §IV-A2).
      edges &= e.dilated(e.roi);
      // Grid px to frame px (a power of two: exact), then truncated.
      e.distance = ChamferDistance(edges, static_cast<float>(k),
                                   static_cast<float>(e.tau));
    }
    e.small_distance =
        DistanceAtRenderScale(e.distance, e.roi, grid_size, e.scale * k,
                              static_cast<float>(e.tau));
  } catch (const cv::Exception& ex) {
    return absl::InternalError(absl::StrCat("image evidence: ", ex.what()));
  }
  return e;
}

}  // namespace posestream::core
