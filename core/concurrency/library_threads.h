#ifndef POSESTREAM_CORE_CONCURRENCY_LIBRARY_THREADS_H_
#define POSESTREAM_CORE_CONCURRENCY_LIBRARY_THREADS_H_

namespace posestream::core {

// Makes OpenCV run its functions on the calling thread. Parallelism here is
// across particles and sessions on our own threads; OpenCV's pool would
// compete with them for the same cores (on 2 cores its hand-offs cost more
// than the small per-frame images gain). Call once at program start.
void RunLibrariesOnCallerThreads();

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_CONCURRENCY_LIBRARY_THREADS_H_
