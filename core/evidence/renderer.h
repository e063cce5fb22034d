#ifndef POSESTREAM_CORE_EVIDENCE_RENDERER_H_
#define POSESTREAM_CORE_EVIDENCE_RENDERER_H_

#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/evidence/bit_mask.h"
#include "core/geometry/body_model.h"
#include "core/geometry/camera.h"
#include "core/geometry/skeleton.h"

namespace posestream::core {

// What the renderer draws for one pose, in the pixel grid of the camera it was
// given (pass Camera::Scaled for a reduced scale). It may be reused between
// renders: only the previous `bounds` are cleared, so do not draw into it.
struct RenderedBody {
  BitMask mask;     // camera size, set inside the body model
  // Set on mask pixels with a 4-neighbour outside it (OutlineWord), unless
  // the renderer's Options::mark_outline is off.
  BitMask outline;
  cv::Rect bounds;  // the mask's bounding box (px); empty if nothing shows
  std::vector<double> span_left, span_right;  // scratch: one polygon's rows
  std::vector<cv::Point2f> hull;              // scratch: one part's outline
  std::vector<cv::Point2f> rings;  // scratch: its projected rings (kRings)
};

// Draws the body model as the silhouette of its solids. Each solid is convex,
// so its silhouette is the convex hull of the projections of its two end
// cross-sections; projecting through Camera keeps the lens distortion.
class BodyRenderer {
 public:
  static constexpr int kMaxRingPoints = 256;
  // How a part's outline is found: the hull of two projected rings of
  // ring_points points each, or PartOutline's tangents (cheaper, and round
  // sections stay round).
  enum class Outline { kRings, kTangents };
  struct Options {
    Outline outline = Outline::kRings;
    // Points on each end cross-section; more is smoother and slower. The
    // polygon is widened to the cross-section's mean width.
    int ring_points = 16;
    // kTangents draws the cross-sections this many times their size.
    double tangent_widen = 1;
    // Off for a caller that reads the outline itself with OutlineWord, which
    // saves storing and clearing it for every render.
    bool mark_outline = true;
    absl::Status Validate() const;
  };

  static absl::StatusOr<std::unique_ptr<BodyRenderer>> Create(
      const Options& options);

  // Renders the 10 parts of a pose (world mm) with the given shape.
  absl::Status Render(const Joints& world_joints, const BodyShape& shape,
                      const Camera& camera, RenderedBody* out) const;
  // Renders arbitrary placed parts (world mm); a part reaching behind the
  // camera is skipped.
  absl::Status RenderParts(std::span<const PlacedPart> parts,
                           const Camera& camera, RenderedBody* out) const;

 private:
  explicit BodyRenderer(const Options& options);
  // The hull (px, counter-clockwise) of a part's two projected rings of
  // ring_points points, projected into `rings` (room for 2 ring_points), into
  // `hull` (room for 2 ring_points + 1); its size, or 0 when the part reaches
  // behind the camera or beyond 1e6 px.
  int RingOutline(const PlacedPart& part, const Camera& camera,
                  cv::Point2f* rings, cv::Point2f* hull) const;
  Options options_;
  std::vector<double> cos_, sin_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_RENDERER_H_
