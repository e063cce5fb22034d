#include "core/tracking/fixed_lag_smoother.h"

#include "absl/strings/str_cat.h"

namespace posestream::core {

absl::Status FixedLagSmoother::Options::Validate() const {
  if (lag < 0 || lag > kMaxLag)
    return absl::InvalidArgumentError(
        absl::StrCat("smoothing lag must be in 0..", kMaxLag, " frames"));
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<FixedLagSmoother>> FixedLagSmoother::Create(
    const Options& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  return std::unique_ptr<FixedLagSmoother>(new FixedLagSmoother(options));
}

void FixedLagSmoother::Record(const Eigen::MatrixXd& particles,
                              const Eigen::VectorXd& weights,
                              const std::vector<int>& ancestors) {
  // Reuse the oldest step's storage once the window is full: a step then
  // allocates nothing.
  Step step;
  if (size() == options_.lag + 1) {
    step = std::move(steps_.front());
    steps_.pop_front();
  }
  step.particles = particles;
  step.weights = weights;
  step.ancestors = ancestors;
  steps_.push_back(std::move(step));
}

const FixedLagSmoother::Step& FixedLagSmoother::At(int back) const {
  return steps_[steps_.size() - 1 - back];
}

const Eigen::MatrixXd& FixedLagSmoother::Particles(int back) const {
  return At(back).particles;
}

Eigen::VectorXd FixedLagSmoother::SmoothedWeights(int back) const {
  Eigen::VectorXd w = At(0).weights;
  for (int b = 0; b < back; ++b) {
    const Step& later = At(b);
    const Eigen::Index earlier_n = At(b + 1).weights.size();
    Eigen::VectorXd down = Eigen::VectorXd::Zero(earlier_n);
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      const int a = i < static_cast<Eigen::Index>(later.ancestors.size())
                        ? later.ancestors[i]
                        : -1;
      if (a >= 0 && a < earlier_n) down[a] += w[i];
    }
    w.swap(down);
  }
  const double total = w.sum();
  if (!(total > 0)) return At(back).weights;
  return w / total;
}

}  // namespace posestream::core
