#ifndef POSESTREAM_CORE_TRACKING_KLD_SAMPLING_H_
#define POSESTREAM_CORE_TRACKING_KLD_SAMPLING_H_

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/status.h"

namespace posestream::core {

// KLD-sampling (Fox, "Adapting the sample size in particle filters through
// KLD-sampling", IJRR 2003): the number of samples that keeps, with
// probability 1 - delta, the Kullback-Leibler distance between the sample
// distribution and the true posterior below epsilon, when the posterior
// occupies `occupied_bins` bins of a grid over the state space. `z` is the
// upper 1 - delta quantile of the standard normal. It grows about linearly
// with the bins: a tight posterior needs few particles, a spread one many.
// 1 for one bin or none.
int KldSampleCount(int occupied_bins, double epsilon, double z);

// Counts the distinct grid cells that a set of states falls in. Each state is
// given as its integer cell coordinates along every binned axis.
class OccupiedBins {
 public:
  void Clear() { keys_.clear(); }
  void Add(std::span<const int64_t> cell);
  // Distinct cells among everything added since Clear.
  int Count();

 private:
  std::vector<uint64_t> keys_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_KLD_SAMPLING_H_
