// The tests' main: OpenCV on the caller's thread, as posestream-server and the
// CLI run it (and as ThreadSanitizer can follow: TBB's pool synchronises
// outside its sight).
#include <gtest/gtest.h>

#include "core/concurrency/library_threads.h"

int main(int argc, char** argv) {
  posestream::core::RunLibrariesOnCallerThreads();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
