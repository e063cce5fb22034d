// JPEG admission and decoding: any bytes, with the server's kind of limits.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/formats/jpeg_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const posestream::core::JpegDecoder* decoder = [] {
    posestream::core::JpegDecoder::Options o;
    o.max_bytes = 1 << 20;
    o.max_width = 1024;
    o.max_height = 1024;
    return new posestream::core::JpegDecoder(o);
  }();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)decoder->ReadSize(bytes);
  (void)decoder->Decode(bytes, cv::Size(640, 480));
  (void)decoder->Decode(bytes);  // any admitted size
  return 0;
}
