#ifndef POSESTREAM_CORE_SUPPORT_RANDOM_H_
#define POSESTREAM_CORE_SUPPORT_RANDOM_H_

#include <array>
#include <cmath>
#include <cstdint>

namespace posestream::core {

// The ziggurat of the standard normal density f(x) = exp(-x^2 / 2), in
// 256 layers of equal area: layer i > 0 is the box [0, x[i]] x [f(x[i]),
// f(x[i + 1])] (x[1] = R, the tail's start; x[256] = 0); layer 0 is the box
// [0, x[0]] x [0, f(R)] with x[0] = V / f(R), whose part beyond R stands for
// the tail. Built on first use.
struct NormalZiggurat {
  static constexpr int kLayers = 256;
  static constexpr double kTailStart = 3.6541528853610088;  // R
  static constexpr double kLayerArea = 4.92867323399e-3;    // V
  NormalZiggurat();
  std::array<double, kLayers + 1> x;
  // x[i + 1] / x[i]: a point of layer i with |u| below it lies under the curve.
  std::array<double, kLayers> inner;
};
inline const NormalZiggurat& Ziggurat() {
  static const NormalZiggurat ziggurat;  // safe in any initialisation order
  return ziggurat;
}

// A small, fast generator (xoshiro256++ seeded through splitmix64) whose output
// is the same on every platform and standard library, so that a seed gives
// bit-identical results everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (uint64_t& s : state_) s = SplitMix(seed);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(state_[0] + state_[3], 23) + state_[0];
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal by the ziggurat method: one 64-bit draw (its low 8 bits
  // pick the layer, its high 53 the signed position) and a multiply for 99 %
  // of the values. The particle filter draws millions per second, where
  // Box-Muller's log and sincos dominated a prediction.
  double Normal() {
    const NormalZiggurat& z = Ziggurat();
    for (;;) {
      const uint64_t bits = Next();
      const int layer = static_cast<int>(bits & 0xff);
      // In [-1, 1): the arithmetic shift keeps the sign.
      const double u =
          static_cast<double>(static_cast<int64_t>(bits) >> 11) * 0x1.0p-52;
      if (std::abs(u) < z.inner[layer]) return u * z.x[layer];
      double value;
      if (NormalOutsideInnerBox(layer, u, &value)) return value;
    }
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // Everything the generator's future output depends on (for snapshots).
  struct State {
    std::array<uint64_t, 4> words{};
  };
  State SaveState() const {
    return {{state_[0], state_[1], state_[2], state_[3]}};
  }
  void RestoreState(const State& s) {
    for (int i = 0; i < 4; ++i) state_[i] = s.words[i];
  }

  // A seed for an independent stream derived from this one's seed and a label.
  static uint64_t Derive(uint64_t seed, uint64_t label) {
    uint64_t x = seed ^ (label * 0x9E3779B97F4A7C15ull);
    return SplitMix(x);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // The ziggurat's rare cases: the tail (layer 0) or the wedge between a
  // layer's inner box and the curve. False when the point is rejected.
  bool NormalOutsideInnerBox(int layer, double u, double* value);
  uint64_t state_[4];
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SUPPORT_RANDOM_H_
