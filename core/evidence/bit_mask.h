#ifndef POSESTREAM_CORE_EVIDENCE_BIT_MASK_H_
#define POSESTREAM_CORE_EVIDENCE_BIT_MASK_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace posestream::core {

// A binary image (px) packed 64 pixels to a word: pixel x of a row is bit
// x % 64 of word x / 64. The rendered masks and the render-scale silhouette
// are held this way so that overlaps are counted with popcount and the outline
// is found with shifts. Every row has a zero word on each side and there is a
// zero row above and below, so neighbours can be read without bounds tests.
class BitMask {
 public:
  BitMask() = default;
  // An all-zero mask of `size` (px).
  explicit BitMask(cv::Size size);
  // Pixels that are non-zero in a CV_8U image.
  static BitMask FromMat(const cv::Mat& image);
  // CV_8U, 255 where set.
  cv::Mat ToMat() const;

  cv::Size size() const { return size_; }
  int words_per_row() const { return words_; }
  // Word 0 of row y (0 <= y < height); words -1 and words_per_row() and rows
  // -1 and height() exist and are zero.
  const uint64_t* row(int y) const { return &data_[Offset(y)]; }
  uint64_t* row(int y) { return &data_[Offset(y)]; }
  std::ptrdiff_t row_stride() const { return stride_; }

  bool at(int x, int y) const { return (row(y)[x >> 6] >> (x & 63)) & 1; }
  // Sets pixels x0..x1 (inclusive, 0 <= x0 <= x1 < width) of row y.
  void SetSpan(int y, int x0, int x1);
  // Zeroes the words that cover `box` (px, inside the mask).
  void ClearBox(const cv::Rect& box);
  // Number of set pixels.
  int64_t Count() const;

  // The word range [first, last] that covers columns box.x .. box.x+width-1.
  static int FirstWord(const cv::Rect& box) { return box.x >> 6; }
  static int LastWord(const cv::Rect& box) {
    return (box.x + box.width - 1) >> 6;
  }

 private:
  std::ptrdiff_t Offset(int y) const { return (y + 1) * stride_ + 1; }
  cv::Size size_;
  int words_ = 0;              // words holding one row's pixels
  std::ptrdiff_t stride_ = 0;  // words + 2 padding words
  std::vector<uint64_t> data_;
};

// Word w of row y of the outline of `mask`: its pixels with a 4-neighbour
// outside the mask or the image. Inline, so that a caller that only reads the
// outline once need not store it.
inline uint64_t OutlineWord(const BitMask& mask, int y, int w) {
  const uint64_t* m = mask.row(y);
  const std::ptrdiff_t stride = mask.row_stride();
  // Bit x of `left` is pixel x - 1, of `right` pixel x + 1.
  const uint64_t left = (m[w] << 1) | (m[w - 1] >> 63);
  const uint64_t right = (m[w] >> 1) | (m[w + 1] << 63);
  const uint64_t inner = left & right & m[w - stride] & m[w + stride];
  return m[w] & ~inner;
}

// OutlineWord for every word covering `box` (px), written into `outline`
// (same size; its words covering `box` are overwritten, others untouched).
void MarkOutline(const BitMask& mask, const cv::Rect& box, BitMask* outline);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_BIT_MASK_H_
