#ifndef POSESTREAM_CORE_EVIDENCE_COMPONENTS_H_
#define POSESTREAM_CORE_EVIDENCE_COMPONENTS_H_

#include <opencv2/core.hpp>

namespace posestream::core {

// The 8-connected components of the non-zero pixels of a CV_8U mask.
struct Components {
  int count = 0;   // labels 0 ... count - 1; 0 is the background
  cv::Mat labels;  // CV_32S, the mask's size
  // CV_32S, count x 5, indexed by cv::CC_STAT_LEFT, _TOP, _WIDTH, _HEIGHT
  // and _AREA (px): each label's bounding box and area. A background
  // without pixels has area 0 and the empty box at 0, 0.
  cv::Mat stats;
};

// What cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8,
// CV_32S) gives, label for label and stat for stat (but the box of an empty
// background, which OpenCV leaves undefined), without the centroids.
// OpenCV's statistics cost four times its labelling (about 45 of 55 us on a
// search region): here they are summed a run of equal labels at a time.
Components LabelComponents(const cv::Mat& mask);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_COMPONENTS_H_
