#ifndef POSESTREAM_TESTS_FUZZ_FUZZ_STATS_H_
#define POSESTREAM_TESTS_FUZZ_FUZZ_STATS_H_

#include <cstdlib>

namespace posestream::fuzz {

// A target's counters of how far its inputs got, one set per process. With
// POSESTREAM_FUZZ_STATS set in the environment, Print gets them at exit (a
// check that a faster target still reaches the code it is meant to).
template <typename Stats, void (*Print)(const Stats&)>
Stats& FuzzStats() {
  static Stats* stats = [] {
    auto* s = new Stats;
    if (std::getenv("POSESTREAM_FUZZ_STATS") != nullptr)
      std::atexit([] { Print(FuzzStats<Stats, Print>()); });
    return s;
  }();
  return *stats;
}

}  // namespace posestream::fuzz

#endif  // POSESTREAM_TESTS_FUZZ_FUZZ_STATS_H_
