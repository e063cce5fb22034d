#ifndef POSESTREAM_CORE_IMAGE_EVIDENCE_H_
#define POSESTREAM_CORE_IMAGE_EVIDENCE_H_

#include <memory>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "core/background_model.h"
#include "core/bit_mask.h"

namespace posestream::core {

// What the likelihood needs from one frame, computed once per frame (DESIGN
// §4). Full-resolution images are in the frame's pixel grid (px).
struct ImageEvidence {
  bool has_person = false;  // false when no silhouette was found
  cv::Rect bounds;          // the silhouette's bounding box, px
  cv::Rect roi;             // region the edge evidence was computed in, px
  cv::Mat silhouette;       // CV_8U 0/255, full resolution
  cv::Mat dilated;  // CV_8U, silhouette dilated by dilation_px (criterion I)
  // CV_32F over `roi` (its pixel (0, 0) is the frame's roi.tl()), px: the
  // distance to the nearest edge near the silhouette, at most tau; tau
  // everywhere outside roi.
  cv::Mat distance;
  BitMask small_silhouette;  // the silhouette at the render scale (E_sil)
  int small_area = 0;        // px at the render scale
  // CV_32F, full-resolution px: `distance` sampled at the full-resolution pixel
  // each render-scale pixel maps to, u = round((u' + 0.5) / scale - 0.5).
  cv::Mat small_distance;
  double scale = 0.25;  // render scale of small_silhouette
  double tau = 0;       // px, truncation of `distance`
};

// `distance` (CV_32F, covering `where` of a frame of size `frame`, px)
// sampled onto the grid `scale` times the frame's size: each reduced pixel
// takes the full pixel its centre falls in, u = round((u' + 0.5) / scale -
// 0.5), as the edge term reads it; pixels falling outside `where` read
// `outside`.
cv::Mat DistanceAtRenderScale(const cv::Mat& distance, const cv::Rect& where,
                              cv::Size frame, double scale, float outside);
// The same for a map covering the whole frame.
cv::Mat DistanceAtRenderScale(const cv::Mat& full, double scale);

class EvidenceExtractor {
 public:
  struct Options {
    double render_scale =
        0.25;  // E_sil is computed at this fraction of the frame size
    int dilation_px = 5;  // criterion I and the edge mask (paper: 5 px)
    double canny_low = 40, canny_high = 110;
    double tau_px = 15;      // truncation of the distance transform
    int roi_margin_px = 24;  // around the silhouette's box
    BackgroundModel::Options background;
    absl::Status Validate() const;
  };

  static absl::StatusOr<std::unique_ptr<EvidenceExtractor>> Create(
      const Options& options, const std::vector<cv::Mat>& background_frames);
  static absl::StatusOr<std::unique_ptr<EvidenceExtractor>> Create(
      const Options& options, std::unique_ptr<BackgroundModel> background);

  // Evidence of one BGR frame of the background's size. `near` (px, optional)
  // is the previous frame's silhouette box, where the person is looked for
  // first.
  absl::StatusOr<ImageEvidence> Extract(const cv::Mat& frame,
                                        const cv::Rect& near = {}) const;
  const BackgroundModel& background() const { return *background_; }
  const Options& options() const { return options_; }

 private:
  EvidenceExtractor(const Options& options,
                    std::unique_ptr<BackgroundModel> background);
  Options options_;
  std::unique_ptr<BackgroundModel> background_;
  cv::Mat dilate_kernel_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_IMAGE_EVIDENCE_H_
