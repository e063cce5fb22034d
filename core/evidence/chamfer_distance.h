#ifndef POSESTREAM_CORE_EVIDENCE_CHAMFER_DISTANCE_H_
#define POSESTREAM_CORE_EVIDENCE_CHAMFER_DISTANCE_H_

#include <opencv2/core.hpp>

namespace posestream::core {

// The distance (px of `edges`) from every pixel to the nearest edge pixel
// (non-zero in the CV_8U `edges`), by the 5x5 chamfer mask of Borgefors: steps
// of 1 (across), 1.4 (diagonal) and 2.1969 (a knight's move), in the 16.16
// fixed point of OpenCV, so that the values are bit for bit those of
// cv::distanceTransform(edges == 0, DIST_L2, DIST_MASK_5). Each value is then
// multiplied by `scale` and truncated at `limit` (both exact for the values
// the likelihood reads: scale is a power of two). CV_32F.
//
// Why not OpenCV's own: its passes carry every pixel's minimum into the next
// through a single chain, which runs at about 12 ns a pixel here (5 % of a
// server's frame under a budget). Here the terms from the rows already done are
// taken for a whole row at once (vectorised), and only the step from the
// neighbour in the same row stays sequential.
cv::Mat ChamferDistance(const cv::Mat& edges, float scale, float limit);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_EVIDENCE_CHAMFER_DISTANCE_H_
