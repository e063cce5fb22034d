// The motion-model file parser (versioned text with a checksum).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/tracking/motion_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<posestream::core::MotionModel> m =
      posestream::core::ParseMotionModel(text);
  if (m.ok()) (void)m->Validate();
  return 0;
}
