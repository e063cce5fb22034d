#ifndef POSESTREAM_CORE_EVIDENCE_PART_OUTLINE_H_
#define POSESTREAM_CORE_EVIDENCE_PART_OUTLINE_H_

#include <opencv2/core.hpp>

#include "core/geometry/body_model.h"
#include "core/geometry/camera.h"

namespace posestream::core {

// The outline of one body part's silhouette in the pixel grid of a camera,
// traced without projecting rings of points, sorting them and taking their
// hull: each end cross-section is projected as an ellipse through the
// camera's linearisation at its centre (the error is second order in
// radius / depth, hundredths of a pixel here), and the outline is the two
// lines that touch both ellipses (exact for round sections) joined by
// samples of each end's outer half.
class PartOutline {
 public:
  // Vertices a trace writes at most.
  static constexpr int kMaxVertices = 10;

  // Writes the outline of `part` (world mm) through `camera` into `vertices`
  // (px, in angular order around the part, a convex polygon up to rounding)
  // and returns their number; 0 when the part reaches behind the camera or
  // projects beyond 1e6 px. The cross-sections are drawn `widen` times their
  // size (1: the part's own silhouette).
  static int Trace(const PlacedPart& part, const Camera& camera, double widen,
                   cv::Point2f* vertices);
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_PART_OUTLINE_H_
