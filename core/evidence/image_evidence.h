#ifndef POSESTREAM_CORE_EVIDENCE_IMAGE_EVIDENCE_H_
#define POSESTREAM_CORE_EVIDENCE_IMAGE_EVIDENCE_H_

#include <memory>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "core/evidence/background_model.h"
#include "core/evidence/bit_mask.h"

namespace posestream::core {

// What the likelihood needs from one frame, computed once per frame (DESIGN
// §4). The images are on the evidence grid: the frame's pixel grid divided by
// `reduction` ("grid px"; grid pixel (i, j) covers frame pixels reduction * i
// .. reduction * i + reduction - 1). Distances are in frame px throughout.
struct ImageEvidence {
  bool has_person = false;  // false when no silhouette was found
  cv::Rect bounds;  // the silhouette's bounding box, frame px (whole grid px)
  // How tall the person is, frame px, for the next frame's solid-object test
  // (BackgroundModel::Options::max_solid_share): this frame's box height when
  // that is taller than the last value shrunk by kPersonHeightShrink, else the
  // shrunk value, so that a part hidden for a while (camouflage, the frame's
  // edge) does not make the person seem small at once; kept over frames
  // without a person. 0: not seen yet.
  int person_height_px = 0;
  int reduction = 1;  // frame px per grid px: 1, 2 or 4
  cv::Rect roi;       // region the edge evidence was computed in, grid px
  cv::Mat silhouette;  // CV_8U 0/255, grid
  // CV_8U, grid: the silhouette dilated by dilation_px frame px, rounded down
  // to whole grid px (criterion I).
  cv::Mat dilated;
  // CV_32F over `roi` (its pixel (0, 0) is the grid's roi.tl()), frame px: the
  // distance to the nearest edge near the silhouette, at most tau; tau
  // everywhere outside roi.
  cv::Mat distance;
  BitMask small_silhouette;  // the silhouette at the render scale (E_sil)
  int small_area = 0;        // px at the render scale
  // CV_32F, frame px: `distance` sampled at the grid pixel each render-scale
  // pixel maps to, u = round((u' + 0.5) / (scale * reduction) - 0.5).
  cv::Mat small_distance;
  double scale = 0.25;  // render scale of small_silhouette, of the frame
  double tau = 0;       // frame px, truncation of `distance`
};

// `distance` (CV_32F, covering `where` of an image of size `frame`, px)
// sampled onto the grid `scale` times the image's size: each reduced pixel
// takes the full pixel its centre falls in, u = round((u' + 0.5) / scale -
// 0.5), as the edge term reads it; pixels falling outside `where` read
// `outside`.
cv::Mat DistanceAtRenderScale(const cv::Mat& distance, const cv::Rect& where,
                              cv::Size frame, double scale, float outside);
// The same for a map covering the whole frame.
cv::Mat DistanceAtRenderScale(const cv::Mat& full, double scale);

// A frame reduced by a whole factor by area averaging (CV_8UC3 in and out).
cv::Mat ReduceFrame(const cv::Mat& frame, int reduction);

class EvidenceExtractor {
 public:
  // Per frame; a person walking away from the camera shrinks far slower.
  static constexpr double kPersonHeightShrink = 0.99;

  struct Options {
    double render_scale =
        0.25;  // E_sil is computed at this fraction of the frame size
    // The evidence is computed on the frame reduced by this factor (1, 2 or
    // 4): at 2, background subtraction, edges and distances cost a quarter,
    // and a JPEG decodes reduced in about half the time. The render scale is
    // 1/4 of the frame, so a grid of 1/2 still has 2 x 2 pixels for each
    // rendered one. Every px option below is in frame px.
    int reduction = 2;
    int dilation_px = 5;  // criterion I and the edge mask (paper: 5 px)
    double canny_low = 40, canny_high = 110;
    double tau_px = 15;      // truncation of the distance transform
    int roi_margin_px = 24;  // around the silhouette's box
    BackgroundModel::Options background;  // its px options in frame px too
    absl::Status Validate() const;
    // `background` with its px options on the evidence grid: the options of
    // a BackgroundModel that Create(options, model) accepts.
    BackgroundModel::Options GridBackground() const;
    cv::Size GridSize(cv::Size frame) const {
      return {frame.width / reduction, frame.height / reduction};
    }
  };

  // The background model on the evidence grid of `frame`-sized frames (px),
  // learned from BGR frames of the empty scene, each of the frame size
  // (reduced by ReduceFrame) or already on the grid (such as JPEGs decoded
  // reduced).
  static absl::StatusOr<std::unique_ptr<BackgroundModel>> LearnBackground(
      const Options& options, const std::vector<cv::Mat>& background_frames,
      cv::Size frame);
  // `background_frames` as for LearnBackground, of the size of frame 0.
  static absl::StatusOr<std::unique_ptr<EvidenceExtractor>> Create(
      const Options& options, const std::vector<cv::Mat>& background_frames);
  // `background` learned on the evidence grid with GridBackground() options.
  static absl::StatusOr<std::unique_ptr<EvidenceExtractor>> Create(
      const Options& options, std::unique_ptr<BackgroundModel> background);

  // Evidence of one BGR frame: of the frame size (reduced by ReduceFrame) or
  // already on the evidence grid (the background's size), such as a JPEG
  // decoded at 1 / reduction. `near` (frame px, optional) is the previous
  // frame's silhouette box, where the person is looked for first;
  // `person_height_px` the previous frame's ImageEvidence::person_height_px.
  absl::StatusOr<ImageEvidence> Extract(const cv::Mat& frame,
                                        const cv::Rect& near = {},
                                        int person_height_px = 0) const;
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

#endif  // POSESTREAM_CORE_EVIDENCE_IMAGE_EVIDENCE_H_
