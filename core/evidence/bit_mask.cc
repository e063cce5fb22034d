#include "core/evidence/bit_mask.h"

#include <algorithm>
#include <bit>

namespace posestream::core {

BitMask::BitMask(cv::Size size)
    : size_(size),
      words_((std::max(0, size.width) + 63) / 64),
      stride_(words_ + 2),
      data_(static_cast<std::size_t>(stride_) * (std::max(0, size.height) + 2),
            0) {}

BitMask BitMask::FromMat(const cv::Mat& image) {
  CV_Assert(image.type() == CV_8U);
  BitMask mask(image.size());
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* in = image.ptr<uint8_t>(y);
    uint64_t* out = mask.row(y);
    for (int x = 0; x < image.cols; ++x) {
      out[x >> 6] |= static_cast<uint64_t>(in[x] != 0) << (x & 63);
    }
  }
  return mask;
}

cv::Mat BitMask::ToMat() const {
  cv::Mat image(size_, CV_8U);
  for (int y = 0; y < size_.height; ++y) {
    uint8_t* out = image.ptr<uint8_t>(y);
    for (int x = 0; x < size_.width; ++x) out[x] = at(x, y) ? 255 : 0;
  }
  return image;
}

void BitMask::SetSpan(int y, int x0, int x1) {
  uint64_t* words = row(y);
  const int w0 = x0 >> 6, w1 = x1 >> 6;
  const uint64_t first = ~uint64_t{0} << (x0 & 63);
  const uint64_t last = ~uint64_t{0} >> (63 - (x1 & 63));
  if (w0 == w1) {
    words[w0] |= first & last;
    return;
  }
  words[w0] |= first;
  for (int w = w0 + 1; w < w1; ++w) words[w] = ~uint64_t{0};
  words[w1] |= last;
}

void BitMask::ClearBox(const cv::Rect& box) {
  if (box.area() <= 0) return;
  const int w0 = FirstWord(box), w1 = LastWord(box);
  for (int y = box.y; y < box.y + box.height; ++y) {
    std::fill(row(y) + w0, row(y) + w1 + 1, uint64_t{0});
  }
}

int64_t BitMask::Count() const {
  int64_t n = 0;
  for (const uint64_t w : data_) n += std::popcount(w);
  return n;
}

void MarkOutline(const BitMask& mask, const cv::Rect& box, BitMask* outline) {
  if (box.area() <= 0) return;
  const int w0 = BitMask::FirstWord(box), w1 = BitMask::LastWord(box);
  for (int y = box.y; y < box.y + box.height; ++y) {
    uint64_t* out = outline->row(y);
    for (int w = w0; w <= w1; ++w) out[w] = OutlineWord(mask, y, w);
  }
}

}  // namespace posestream::core
