#include "core/concurrency/library_threads.h"

#include <opencv2/core/utility.hpp>

namespace posestream::core {

void RunLibrariesOnCallerThreads() { cv::setNumThreads(0); }

}  // namespace posestream::core
