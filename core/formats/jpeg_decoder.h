#ifndef POSESTREAM_CORE_FORMATS_JPEG_DECODER_H_
#define POSESTREAM_CORE_FORMATS_JPEG_DECODER_H_

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string_view>

#include "absl/status/statusor.h"

namespace posestream::core {

// JPEG admission and decoding with libturbojpeg. Only JPEG is ever decoded: the
// header is read first, and a frame whose declared size is over the limits or
// not the expected size is refused without allocating its image.
class JpegDecoder {
 public:
  struct Options {
    std::size_t max_bytes = 4u << 20;         // compressed size limit
    int max_width = 4096, max_height = 4096;  // px, declared in the header
    absl::Status Validate() const;
  };

  explicit JpegDecoder(const Options& options);
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // The declared size (px) of a JPEG, from its header alone.
  absl::StatusOr<cv::Size> ReadSize(std::string_view bytes) const;
  // Decodes to 8-bit BGR. `expected` (when not empty) is the only size
  // accepted. With `reduction` 2 or 4 the image is decoded at 1/2 or 1/4 of
  // its size (libturbojpeg's scaled inverse DCT, about half the time at 1/2);
  // its size must then divide by `reduction`.
  absl::StatusOr<cv::Mat> Decode(std::string_view bytes, cv::Size expected = {},
                                 int reduction = 1) const;

 private:
  Options options_;
  void* handle_;  // tjhandle
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_JPEG_DECODER_H_
