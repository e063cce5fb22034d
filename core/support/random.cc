#include "core/support/random.h"

namespace posestream::core {
namespace {

double Density(double x) { return std::exp(-0.5 * x * x); }

}  // namespace

NormalZiggurat::NormalZiggurat() {
  x[0] = kLayerArea / Density(kTailStart);
  x[1] = kTailStart;
  // Each layer above has the same area V: x[i] (f(x[i]) - f(x[i - 1])) = V.
  for (int i = 2; i < kLayers; ++i)
    x[i] = std::sqrt(-2 * std::log(kLayerArea / x[i - 1] + Density(x[i - 1])));
  x[kLayers] = 0;
  for (int i = 0; i < kLayers; ++i) inner[i] = x[i + 1] / x[i];
}

bool Rng::NormalOutsideInnerBox(int layer, double u, double* value) {
  const NormalZiggurat& z = Ziggurat();
  const double r = z.kTailStart;
  if (layer == 0) {
    // Marsaglia's tail method: R + a with a exponential of rate R, accepted
    // with probability exp(-a^2 / 2).
    double a, b;
    do {
      a = -std::log(1.0 - Uniform()) / r;
      b = -std::log(1.0 - Uniform());
    } while (2 * b < a * a);
    *value = u < 0 ? -(r + a) : r + a;
    return true;
  }
  // The wedge: accept when a height uniform in the layer falls under f.
  const double at = u * z.x[layer];
  const double low = Density(z.x[layer]) / Density(at);       // at most 1
  const double high = Density(z.x[layer + 1]) / Density(at);  // at least 1
  if (low + Uniform() * (high - low) < 1) {
    *value = at;
    return true;
  }
  return false;
}

}  // namespace posestream::core
