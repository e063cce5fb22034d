// The pose CSV parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/formats/pose_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)posestream::core::ParsePoseCsv(text);
  return 0;
}
