#ifndef POSESTREAM_CORE_TRACKING_FIXED_LAG_SMOOTHER_H_
#define POSESTREAM_CORE_TRACKING_FIXED_LAG_SMOOTHER_H_

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"

namespace posestream::core {

// A filter's one-step prediction as a Gaussian, for backward smoothing: the
// rows `rows` of the next particle are N(offset + predict * particle,
// diag(sigma^2)) given the particle; `angle[k]` marks a row compared modulo
// 2 pi. Rows the prediction does not depend on the last state for (drawn
// afresh) or copies it exactly are left out.
struct LinearGaussianTransition {
  std::vector<int> rows;
  Eigen::MatrixXd predict;  // rows.size() x state rows
  Eigen::VectorXd offset, sigma;
  std::vector<bool> angle;
};

// A fixed-lag smoother by ancestry tracing (Kitagawa 1996): the posterior of
// the frame `back` steps ago, given the frames since, is the current weights
// carried down the resampling lineage to that frame's particles. It keeps the
// last lag + 1 particle sets. Path degeneracy (few distinct ancestors) grows
// with the lag, so it is meant for lags of a few frames.
class FixedLagSmoother {
 public:
  enum class Method {
    // Each last-step particle's weight goes to its ancestor: exact for the
    // particles' joint paths, but few distinct ancestors survive a few
    // resamplings, so the answer rests on few particles.
    kAncestry,
    // Forward filtering, backward smoothing of the marginals (Doucet,
    // Godsill, Andrieu 2000): weights flow back through the transition
    // density to every particle of the earlier step, not only to ancestors.
    // Costs N^2 kernel evaluations per step and N^2 numbers per step held.
    kBackward,
  };
  struct Options {
    // Filter steps (tracked frames) an answer waits for; 0 keeps nothing.
    // Memory is (lag + 1) particle matrices.
    int lag = 0;
    Method method = Method::kAncestry;
    LinearGaussianTransition transition;  // kBackward only
    absl::Status Validate() const;  // lag in 0..kMaxLag
  };
  static constexpr int kMaxLag = 60;

  static absl::StatusOr<std::unique_ptr<FixedLagSmoother>> Create(
      const Options& options);

  // Records one filter step: `particles` (one column per particle, the
  // filter's layout), their normalised `weights`, and for every particle i
  // `ancestors[i]`, the column of the previous step's particles it was drawn
  // from, or -1 when it has none (re-seeded, or the first step after an
  // initialisation). A step whose particle count differs from the last one's
  // is fine: ancestors index the previous step's own columns. An ancestor out
  // of range counts as none.
  void Record(const Eigen::MatrixXd& particles, const Eigen::VectorXd& weights,
              const std::vector<int>& ancestors);
  // Steps held (at most lag + 1).
  int size() const { return static_cast<int>(steps_.size()); }
  // The particles recorded `back` steps before the last (0: the last), with
  // back < size().
  const Eigen::MatrixXd& Particles(int back) const;
  // Their smoothed weights, normalised. kAncestry: each last-step particle's
  // weight goes to its ancestor `back` steps earlier; weight on lineages cut
  // by a re-seed is dropped, and when all of it is, that step's own
  // (filtered) weights. kBackward: see Method.
  Eigen::VectorXd SmoothedWeights(int back) const;
  // Forgets every step (a filter re-initialised or restored).
  void Clear() { steps_.clear(); }
  const Options& options() const { return options_; }

 private:
  explicit FixedLagSmoother(const Options& options) : options_(options) {}
  struct Step {
    Eigen::MatrixXd particles;
    Eigen::VectorXd weights;
    std::vector<int> ancestors;
    // kBackward: f(this step's i | previous step's j) / sum_l w(l) f(i | l),
    // made once when the step is recorded. Empty for the first step.
    Eigen::MatrixXd backward;
  };
  Eigen::MatrixXd BackwardKernel(const Step& earlier, const Step& later) const;
  const Step& At(int back) const;
  Eigen::VectorXd AncestryWeights(int back) const;
  Eigen::VectorXd BackwardWeights(int back) const;

  Options options_;
  std::deque<Step> steps_;  // oldest first
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_TRACKING_FIXED_LAG_SMOOTHER_H_
