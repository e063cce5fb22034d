#include "core/evidence/chamfer_distance.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

namespace posestream::core {
namespace {

// OpenCV's fixed point for the mask's steps (16 fractional bits, rounded).
constexpr int kShift = 16;
uint32_t Fixed(float step) {
  return static_cast<uint32_t>(std::lround(step * (1 << kShift)));
}
// Outside the image: far enough that nothing reaches an edge through it, low
// enough that adding a step never overflows.
constexpr uint32_t kFar = INT_MAX >> 2;
// Two columns and two rows of kFar around the image: the mask reaches two px.
constexpr int kBorder = 2;

// out[j] = min over the five steps from row r1 (one row away) and the two
// from row r2 (two rows away) of pixel j; for both passes, since the mask is
// symmetric: the forward pass reads the rows above, the backward the rows
// below. Rows are offset by kBorder, so j - 2 ... j + 2 exist.
void RowsTerm(const uint32_t* r1, const uint32_t* r2, int width, uint32_t hv,
              uint32_t diag, uint32_t knight, uint32_t* out) {
  for (int j = 0; j < width; ++j) {
    uint32_t t = std::min(r2[j - 1], r2[j + 1]) + knight;
    t = std::min(t, std::min(r1[j - 2], r1[j + 2]) + knight);
    t = std::min(t, std::min(r1[j - 1], r1[j + 1]) + diag);
    out[j] = std::min(t, r1[j] + hv);
  }
}

}  // namespace

cv::Mat ChamferDistance(const cv::Mat& edges, float scale, float limit) {
  CV_Assert(edges.type() == CV_8U);
  const int w = edges.cols, h = edges.rows;
  cv::Mat out(edges.size(), CV_32F);
  if (w == 0 || h == 0) return out;
  const uint32_t hv = Fixed(1.0f), diag = Fixed(1.4f), knight = Fixed(2.1969f);
  const int stride = w + 2 * kBorder;
  std::vector<uint32_t> dist(static_cast<size_t>(stride) * (h + 2 * kBorder),
                             kFar);
  std::vector<uint32_t> term(w);
  const auto row = [&](int y) {
    return dist.data() + static_cast<size_t>(y + kBorder) * stride + kBorder;
  };
  // Forward: from the rows above, then left to right along the row.
  for (int y = 0; y < h; ++y) {
    RowsTerm(row(y - 1), row(y - 2), w, hv, diag, knight, term.data());
    const uint8_t* e = edges.ptr<uint8_t>(y);
    uint32_t* d = row(y);
    uint32_t left = kFar;
    for (int x = 0; x < w; ++x) {
      left = e[x] != 0 ? 0 : std::min(term[x], left + hv);
      d[x] = left;
    }
  }
  // Backward: from the rows below, then right to left; the result in px.
  const float unit = 1.0f / (1 << kShift);
  for (int y = h - 1; y >= 0; --y) {
    RowsTerm(row(y + 1), row(y + 2), w, hv, diag, knight, term.data());
    uint32_t* d = row(y);
    float* o = out.ptr<float>(y);
    uint32_t right = kFar;
    for (int x = w - 1; x >= 0; --x) {
      right = std::min(d[x], std::min(term[x], right + hv));
      d[x] = right;
      o[x] = std::min(static_cast<float>(std::min(right, kFar)) * unit * scale,
                      limit);
    }
  }
  return out;
}

}  // namespace posestream::core
