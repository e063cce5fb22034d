#include "core/tracking/fixed_lag_smoother.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace posestream::core {

absl::Status FixedLagSmoother::Options::Validate() const {
  if (lag < 0 || lag > kMaxLag)
    return absl::InvalidArgumentError(
        absl::StrCat("smoothing lag must be in 0..", kMaxLag, " frames"));
  if (method == Method::kBackward) {
    const LinearGaussianTransition& t = transition;
    const Eigen::Index m = static_cast<Eigen::Index>(t.rows.size());
    if (m == 0 || t.predict.rows() != m || t.offset.size() != m ||
        t.sigma.size() != m || static_cast<Eigen::Index>(t.angle.size()) != m ||
        !(t.sigma.array() > 0).all())
      return absl::InvalidArgumentError(
          "backward smoothing needs a transition with a positive sigma for "
          "every row it compares");
  }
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
  if (options_.method == Method::kBackward && !steps_.empty()) {
    step.backward = BackwardKernel(steps_.back(), step);
  } else {
    step.backward.resize(0, 0);
  }
  steps_.push_back(std::move(step));
}

const FixedLagSmoother::Step& FixedLagSmoother::At(int back) const {
  return steps_[steps_.size() - 1 - back];
}

const Eigen::MatrixXd& FixedLagSmoother::Particles(int back) const {
  return At(back).particles;
}

Eigen::VectorXd FixedLagSmoother::SmoothedWeights(int back) const {
  return options_.method == Method::kBackward ? BackwardWeights(back)
                                              : AncestryWeights(back);
}

Eigen::VectorXd FixedLagSmoother::AncestryWeights(int back) const {
  // The newest step's weights are the filter's own: normalising them again
  // would move its answer by a rounding error.
  if (back == 0) return At(0).weights;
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

Eigen::MatrixXd FixedLagSmoother::BackwardKernel(const Step& earlier,
                                                 const Step& later) const {
  const LinearGaussianTransition& t = options_.transition;
  const Eigen::Index m = static_cast<Eigen::Index>(t.rows.size());
  const Eigen::Index n_later = later.particles.cols();
  const Eigen::Index n_earlier = earlier.particles.cols();
  const Eigen::VectorXd inv_sigma = t.sigma.cwiseInverse();
  // Every earlier particle's predicted mean and every later particle, on the
  // compared rows.
  const Eigen::MatrixXd mean =
      (t.predict * earlier.particles).colwise() + t.offset;  // m x n_earlier
  Eigen::MatrixXd log_f = Eigen::MatrixXd::Zero(n_later, n_earlier);
  for (Eigen::Index k = 0; k < m; ++k) {
    const auto next = later.particles.row(t.rows[k]);
    for (Eigen::Index j = 0; j < n_earlier; ++j) {
      for (Eigen::Index i = 0; i < n_later; ++i) {
        double d = next[i] - mean(k, j);
        if (t.angle[k]) d = std::remainder(d, 2 * std::numbers::pi);
        d *= inv_sigma[k];
        log_f(i, j) -= 0.5 * d * d;
      }
    }
  }
  // Row i: f_ij / sum_l w_s(l) f_il, scaled by its largest term first (the
  // ratio does not change; exp does not underflow).
  Eigen::MatrixXd kernel = Eigen::MatrixXd::Zero(n_later, n_earlier);
  for (Eigen::Index i = 0; i < n_later; ++i) {
    double top = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n_earlier; ++j) {
      if (earlier.weights[j] > 0) top = std::max(top, log_f(i, j));
    }
    if (!std::isfinite(top)) continue;
    double denominator = 0;
    for (Eigen::Index j = 0; j < n_earlier; ++j) {
      kernel(i, j) = std::exp(log_f(i, j) - top);
      denominator += earlier.weights[j] * kernel(i, j);
    }
    if (denominator > 0) kernel.row(i) /= denominator;
  }
  return kernel;
}

Eigen::VectorXd FixedLagSmoother::BackwardWeights(int back) const {
  Eigen::VectorXd w = At(0).weights;  // w_{s+1 | last}
  for (int b = 0; b < back; ++b) {
    const Step& later = At(b);
    const Step& earlier = At(b + 1);
    // w_s(j) sum_i w_{s+1|last}(i) f_ij / sum_l w_s(l) f_il.
    Eigen::VectorXd down =
        (later.backward.transpose() * w).cwiseProduct(earlier.weights);
    const double total = down.sum();
    w = total > 0 ? Eigen::VectorXd(down / total) : earlier.weights;
  }
  return w;
}

}  // namespace posestream::core
