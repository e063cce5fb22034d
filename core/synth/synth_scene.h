#ifndef POSESTREAM_CORE_SYNTH_SYNTH_SCENE_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_SCENE_H_

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry/camera.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_occluder.h"
#include "core/synth/synth_person.h"
#include "core/synth/synth_random.h"

namespace posestream::core {

// Colours of the synthetic subject's clothes and skin (BGR, 0..255).
struct SynthAppearance {
  cv::Vec3f shirt, trousers, skin, hair, shoes;
  static SynthAppearance FromSeed(uint64_t seed);
};

// Renders the synthetic scene seen by one camera: a textured room with a floor,
// and a person drawn with smooth solids (ellipsoids, capsules, feet, hands)
// that are deliberately not the tracker's body model, lit by one directional
// light with a soft floor shadow and sensor noise. Ray casting through the
// camera's own distortion keeps the picture consistent with the calibration.
class SceneRenderer {
 public:
  SceneRenderer(const Camera& camera, uint64_t scene_seed);

  // The empty scene without noise (BGR, CV_8UC3).
  const cv::Mat& background() const { return background_; }
  // An empty-scene frame with sensor noise.
  cv::Mat RenderEmpty(SynthRng& rng) const;
  // A frame with the person at `pose`, and `occluder` (optional) wherever it
  // is nearer the camera than the person.
  cv::Mat RenderPerson(const WalkFrame& pose, const SynthBody& body,
                       const SynthAppearance& look, SynthRng& rng,
                       const Panel* occluder = nullptr) const;
  const Camera& camera() const { return camera_; }

 private:
  void DrawPanel(const Panel& panel, const cv::Rect& person_roi,
                 const std::vector<Hit>& person_hits, cv::Mat* frame) const;
  void AddNoise(cv::Mat* frame, SynthRng& rng) const;

  Camera camera_;
  std::vector<Eigen::Vector3f> rays_;  // world-frame unit ray per pixel
  std::vector<Eigen::Vector3f>
      floor_points_;  // world point on the floor per pixel
  std::vector<uint8_t> is_floor_;
  cv::Mat background_;  // CV_8UC3
  cv::Mat noise_;  // CV_16SC3, larger than the frame; a random window per frame
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_SCENE_H_
