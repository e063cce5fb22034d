#include "core/evidence/components.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace posestream::core {

Components LabelComponents(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8U);
  Components c;
  c.count = cv::connectedComponents(mask, c.labels, 8, CV_32S);
  c.stats.create(c.count, cv::CC_STAT_MAX, CV_32S);
  for (int i = 0; i < c.count; ++i) {
    int* s = c.stats.ptr<int>(i);
    s[cv::CC_STAT_LEFT] = mask.cols;  // min x, until the widths are made
    s[cv::CC_STAT_TOP] = mask.rows;   // min y
    s[cv::CC_STAT_WIDTH] = -1;        // max x
    s[cv::CC_STAT_HEIGHT] = -1;       // max y
    s[cv::CC_STAT_AREA] = 0;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* row = c.labels.ptr<int>(y);
    for (int x = 0; x < mask.cols;) {
      const int label = row[x];
      const int start = x;
      while (x < mask.cols && row[x] == label) ++x;
      int* s = c.stats.ptr<int>(label);
      s[cv::CC_STAT_LEFT] = std::min(s[cv::CC_STAT_LEFT], start);
      s[cv::CC_STAT_TOP] = std::min(s[cv::CC_STAT_TOP], y);
      s[cv::CC_STAT_WIDTH] = std::max(s[cv::CC_STAT_WIDTH], x - 1);
      s[cv::CC_STAT_HEIGHT] = y;
      s[cv::CC_STAT_AREA] += x - start;
    }
  }
  for (int i = 0; i < c.count; ++i) {
    int* s = c.stats.ptr<int>(i);
    if (s[cv::CC_STAT_AREA] == 0) {  // an empty background: no box
      s[cv::CC_STAT_LEFT] = s[cv::CC_STAT_TOP] = 0;
      s[cv::CC_STAT_WIDTH] = s[cv::CC_STAT_HEIGHT] = 0;
      continue;
    }
    s[cv::CC_STAT_WIDTH] = s[cv::CC_STAT_WIDTH] - s[cv::CC_STAT_LEFT] + 1;
    s[cv::CC_STAT_HEIGHT] = s[cv::CC_STAT_HEIGHT] - s[cv::CC_STAT_TOP] + 1;
  }
  return c;
}

}  // namespace posestream::core
