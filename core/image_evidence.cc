#include "core/image_evidence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "absl/strings/str_cat.h"

namespace posestream::core {
cv::Mat DistanceAtRenderScale(const cv::Mat& full, double scale) {
  const cv::Size small(static_cast<int>(std::lround(full.cols * scale)),
                       static_cast<int>(std::lround(full.rows * scale)));
  cv::Mat out(small, CV_32F);
  const double inv = 1.0 / scale;
  const auto full_index = [inv](int i, int size) {
    return std::clamp(static_cast<int>(std::lround((i + 0.5) * inv - 0.5)), 0,
                      size - 1);
  };
  std::vector<int> columns(small.width);
  for (int x = 0; x < small.width; ++x) columns[x] = full_index(x, full.cols);
  for (int y = 0; y < small.height; ++y) {
    const float* src = full.ptr<float>(full_index(y, full.rows));
    float* dst = out.ptr<float>(y);
    for (int x = 0; x < small.width; ++x) dst[x] = src[columns[x]];
  }
  return out;
}

absl::Status EvidenceExtractor::Options::Validate() const {
  if (!(render_scale > 0.05 && render_scale <= 1))
    return absl::InvalidArgumentError("render_scale must be in (0.05, 1]");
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

absl::StatusOr<std::unique_ptr<EvidenceExtractor>> EvidenceExtractor::Create(
    const Options& options, const std::vector<cv::Mat>& background_frames) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<BackgroundModel>> bg =
      BackgroundModel::Create(options.background, background_frames);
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
  const int k = 2 * options.dilation_px + 1;
  dilate_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
}

absl::StatusOr<ImageEvidence> EvidenceExtractor::Extract(
    const cv::Mat& frame, const cv::Rect& near) const {
  absl::StatusOr<Silhouette> sil = background_->Extract(frame, near);
  if (!sil.ok()) return sil.status();
  ImageEvidence e;
  e.scale = options_.render_scale;
  e.tau = options_.tau_px;
  e.silhouette = std::move(sil->mask);
  e.bounds = sil->bounds;
  e.has_person = sil->area > 0;
  const cv::Size small(static_cast<int>(std::lround(frame.cols * e.scale)),
                       static_cast<int>(std::lround(frame.rows * e.scale)));
  e.distance = cv::Mat(frame.size(), CV_32F, cv::Scalar(e.tau));
  try {
    // Dilation only reaches dilation_px beyond the silhouette's box.
    e.dilated = cv::Mat::zeros(frame.size(), CV_8U);
    if (e.has_person) {
      const int d = options_.dilation_px + 1;
      const cv::Rect grown =
          cv::Rect(e.bounds.x - d, e.bounds.y - d, e.bounds.width + 2 * d,
                   e.bounds.height + 2 * d) &
          cv::Rect(0, 0, frame.cols, frame.rows);
      cv::Mat part = e.dilated(grown);
      cv::dilate(e.silhouette(grown), part, dilate_kernel_);
    }
    cv::Mat resized;
    cv::resize(e.silhouette, resized, small, 0, 0, cv::INTER_AREA);
    cv::threshold(resized, resized, 127, 255, cv::THRESH_BINARY);
    e.small_silhouette = BitMask::FromMat(resized);
    e.small_area = static_cast<int>(e.small_silhouette.Count());
    if (e.has_person) {
      const int m = options_.roi_margin_px;
      e.roi = cv::Rect(e.bounds.x - m, e.bounds.y - m, e.bounds.width + 2 * m,
                       e.bounds.height + 2 * m) &
              cv::Rect(0, 0, frame.cols, frame.rows);
      cv::Mat grey, edges;
      cv::cvtColor(frame(e.roi), grey, cv::COLOR_BGR2GRAY);
      cv::Canny(grey, edges, options_.canny_low, options_.canny_high);
      // Edges of the background are suppressed by the dilated silhouette (paper
      // §IV-A2).
      edges &= e.dilated(e.roi);
      cv::Mat no_edge = edges == 0, dist;
      cv::distanceTransform(no_edge, dist, cv::DIST_L2, cv::DIST_MASK_5);
      cv::min(dist, e.tau, dist);
      dist.copyTo(e.distance(e.roi));
    }
    e.small_distance = DistanceAtRenderScale(e.distance, e.scale);
  } catch (const cv::Exception& ex) {
    return absl::InternalError(absl::StrCat("image evidence: ", ex.what()));
  }
  return e;
}

}  // namespace posestream::core
