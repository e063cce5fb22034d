// The .cal parser, and projection through whatever it accepts.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/geometry/camera.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<posestream::core::Calibration> cal =
      posestream::core::ParseCal(text);
  if (!cal.ok()) return 0;
  absl::StatusOr<posestream::core::Camera> camera =
      posestream::core::Camera::Create(*cal);
  if (!camera.ok()) return 0;
  (void)camera->Project(Eigen::Vector3d(100, 200, 3000));
  (void)camera->PixelToWorldRay(Eigen::Vector2d(320, 240));
  (void)posestream::core::ParseCal(posestream::core::FormatCal(*cal));
  return 0;
}
