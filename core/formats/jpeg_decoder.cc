#include "core/formats/jpeg_decoder.h"

#include <turbojpeg.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace posestream::core {

absl::Status JpegDecoder::Options::Validate() const {
  if (max_bytes < 128 || max_bytes > (256u << 20))
    return absl::InvalidArgumentError("max_bytes must be in 128 B..256 MiB");
  if (max_width < 1 || max_height < 1 || max_width > 16384 ||
      max_height > 16384) {
    return absl::InvalidArgumentError(
        "max_width and max_height must be in 1..16384");
  }
  return absl::OkStatus();
}

JpegDecoder::JpegDecoder(const Options& options)
    : options_(options), handle_(tjInitDecompress()) {}

JpegDecoder::~JpegDecoder() {
  if (handle_) tjDestroy(static_cast<tjhandle>(handle_));
}

absl::StatusOr<cv::Size> JpegDecoder::ReadSize(std::string_view bytes) const {
  if (!handle_)
    return absl::InternalError("JPEG decoder could not be initialised");
  if (bytes.empty()) return absl::InvalidArgumentError("empty frame");
  if (bytes.size() > options_.max_bytes) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame of ", bytes.size(), " bytes is larger than the limit of ",
        options_.max_bytes));
  }
  // JPEG starts with SOI (FF D8) and a marker: refuse PNG, GIF and anything
  // else here.
  if (bytes.size() < 4 || static_cast<uint8_t>(bytes[0]) != 0xFF ||
      static_cast<uint8_t>(bytes[1]) != 0xD8 ||
      static_cast<uint8_t>(bytes[2]) != 0xFF) {
    return absl::InvalidArgumentError(
        "frame is not a JPEG (no start-of-image marker)");
  }
  int width = 0, height = 0, subsampling = 0, colourspace = 0;
  if (tjDecompressHeader3(static_cast<tjhandle>(handle_),
                          reinterpret_cast<const unsigned char*>(bytes.data()),
                          static_cast<unsigned long>(bytes.size()), &width,
                          &height, &subsampling, &colourspace) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame is not a readable JPEG: ", tjGetErrorStr2(handle_)));
  }
  if (width < 1 || height < 1 || width > options_.max_width ||
      height > options_.max_height) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "JPEG declares %dx%d px, outside the limit of %dx%d", width, height,
        options_.max_width, options_.max_height));
  }
  return cv::Size(width, height);
}

absl::StatusOr<cv::Mat> JpegDecoder::Decode(std::string_view bytes,
                                            cv::Size expected,
                                            int reduction) const {
  if (reduction != 1 && reduction != 2 && reduction != 4)
    return absl::InvalidArgumentError("JPEG reduction must be 1, 2 or 4");
  absl::StatusOr<cv::Size> size = ReadSize(bytes);
  if (!size.ok()) return size.status();
  if (!expected.empty() && *size != expected) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "JPEG is %dx%d px, the session expects %dx%d", size->width,
        size->height, expected.width, expected.height));
  }
  if (size->width % reduction != 0 || size->height % reduction != 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("JPEG of %dx%d px cannot be reduced by %d",
                        size->width, size->height, reduction));
  }
  const cv::Size out(size->width / reduction, size->height / reduction);
  cv::Mat image(out, CV_8UC3);
  // Asked for the reduced size, libturbojpeg scales in the inverse DCT.
  if (tjDecompress2(static_cast<tjhandle>(handle_),
                    reinterpret_cast<const unsigned char*>(bytes.data()),
                    static_cast<unsigned long>(bytes.size()), image.data,
                    out.width, 0, out.height, TJPF_BGR,
                    TJFLAG_ACCURATEDCT) != 0) {
    // Corrupt data after a good header: libturbojpeg reports and we refuse the
    // frame.
    return absl::InvalidArgumentError(
        absl::StrCat("JPEG data is corrupt: ", tjGetErrorStr2(handle_)));
  }
  return image;
}

}  // namespace posestream::core
