#ifndef POSESTREAM_CORE_SYNTH_SYNTH_RANDOM_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_RANDOM_H_

#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/support/random.h"

namespace posestream::core {

// The synthesiser's random numbers: Rng's uniform draws with Box-Muller
// normals, so that a dataset seed generates the same dataset in every version
// (the filter uses Rng::Normal's faster ziggurat; datasets predate it).
class SynthRng {
 public:
  explicit SynthRng(uint64_t seed) : rng_(seed) {}

  uint64_t Next() { return rng_.Next(); }
  double Uniform() { return rng_.Uniform(); }
  double Uniform(double lo, double hi) { return rng_.Uniform(lo, hi); }
  // Standard normal (Box-Muller; one value per call, the pair's second is
  // kept).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  Rng rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_RANDOM_H_
