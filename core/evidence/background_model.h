#ifndef POSESTREAM_CORE_EVIDENCE_BACKGROUND_MODEL_H_
#define POSESTREAM_CORE_EVIDENCE_BACKGROUND_MODEL_H_

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace posestream::core {

// The person's silhouette in one frame (px, image frame).
struct Silhouette {
  cv::Mat mask;     // CV_8U, frame size, 255 on the person
  cv::Rect bounds;  // bounding box of the mask; empty when no person was found
  int area = 0;     // px
};

// Per-pixel colour mean and spread of an empty scene, and background
// subtraction against it (DESIGN §4, image evidence).
class BackgroundModel {
 public:
  struct Options {
    // At most this many background frames are used (hostile-input limit).
    int max_frames = 300;
    // A pixel is foreground when some channel differs from the mean by more
    // than threshold_sigmas spreads (each spread at least min_spread grey
    // levels).
    double threshold_sigmas = 4.0;
    double min_spread = 5.0;
    // Pixels darker than the background by a factor in [shadow_min_ratio, 1)
    // with little change in chromaticity are shadow, not person.
    bool suppress_shadows = true;
    double shadow_min_ratio = 0.45;
    double shadow_max_chroma = 0.04;
    // Morphological clean-up (kernel sides, px; 0 disables).
    int open_size = 3;
    int close_size = 7;
    // A component smaller than this (px) is not a person.
    int min_area = 200;
    // A component that fills more than this share of its bounding box is a
    // solid object (a panel, a door, a box), not a person, whose limbs leave
    // most of their box empty (a walker fills 0.4-0.65 of it): the largest
    // other component is taken when there is one. 1 turns the test off.
    double max_box_fill = 0.8;
    // A part of the chosen component into which a square this share of the
    // person's height fits is a solid object touching the person (a panel
    // passing in front): no body part is that wide (a walker's widest square,
    // the trunk, is under 0.25 of the height). It is cut away, with a seam of
    // close_size px, and the largest piece left is the person, if it is at
    // least half their height (else no person: a foot beside the panel is
    // too little to place a body on). Needs the person's height (Extract's
    // person_height_px); 0 turns the test off.
    double max_solid_share = 0.4;
    // With a previous silhouette's box, only that box grown by this margin
    // (px) is searched; the whole frame is searched when the person is not
    // found well inside it. 0 always searches the whole frame.
    int search_margin_px = 64;
    absl::Status Validate() const;
  };

  // Learns the model one frame at a time, so that a caller decoding frames
  // never holds more than one of them.
  class Builder {
   public:
    explicit Builder(const Options& options);
    // 8-bit BGR frames of one size, at most max_frames of them.
    absl::Status Add(const cv::Mat& frame);
    // The model of the frames added so far (at least one); resets the builder.
    absl::StatusOr<std::unique_ptr<BackgroundModel>> Build();
    int frames() const { return frames_; }

   private:
    Options options_;
    cv::Mat sum_, sum_sq_;  // CV_32SC3
    int frames_ = 0;
  };

  // Learns the model from 1..max_frames BGR frames of one size.
  static absl::StatusOr<std::unique_ptr<BackgroundModel>> Create(
      const Options& options, const std::vector<cv::Mat>& frames);

  // The largest connected foreground component of a BGR frame of the model's
  // size. `near` (px, optional) is where the person was in the previous frame;
  // `person_height_px` (px, optional, 0: unknown) how tall the person was
  // when last seen whole, for the solid-object test (max_solid_share).
  absl::StatusOr<Silhouette> Extract(const cv::Mat& frame,
                                     const cv::Rect& near = {},
                                     int person_height_px = 0) const;
  // The raw per-pixel foreground decision (before clean-up), CV_8U 0/255.
  absl::StatusOr<cv::Mat> RawForeground(const cv::Mat& frame) const;

  cv::Size size() const { return mean_[0].size(); }

 private:
  BackgroundModel(const Options& options, cv::Mat mean, const cv::Mat& spread);
  absl::Status CheckFrame(const cv::Mat& frame) const;
  // The raw decision for `region` of the frame into `fg` (region-sized).
  void RawForegroundIn(const cv::Mat& frame, const cv::Rect& region,
                       cv::Mat fg) const;
  // `solid_side` (px; 0: no test) is the side of the smallest square that
  // marks a solid object.
  absl::StatusOr<Silhouette> ExtractIn(const cv::Mat& frame,
                                       const cv::Rect& region,
                                       int solid_side) const;
  Options options_;
  // Each BGR channel apart (CV_32F, grey levels), so that the per-pixel test
  // runs on plain arrays and vectorises.
  std::array<cv::Mat, 3> mean_;
  // threshold_sigmas * max(spread, min_spread); the spread itself is not kept
  // (a session holds 3.7 MB less).
  std::array<cv::Mat, 3> threshold_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_BACKGROUND_MODEL_H_
