#include "core/tracking/fixed_lag_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/tracking/particle_filter.h"
#include "core/tracking/tracking_session.h"
#include "tests/tracking/session_test_data.h"

namespace posestream::core {
namespace {

// A particle set of one row: particle i's value is `values[i]`.
Eigen::MatrixXd Row(std::initializer_list<double> values) {
  Eigen::MatrixXd m(1, static_cast<int>(values.size()));
  int i = 0;
  for (double v : values) m(0, i++) = v;
  return m;
}

Eigen::VectorXd Vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<int>(values.size()));
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

FixedLagSmoother::Options Lag(int lag) {
  FixedLagSmoother::Options o;
  o.lag = lag;
  return o;
}

// Three steps of three particles, drawn by hand:
//   step 0: a0 a1 a2 (weights .2 .3 .5)
//   step 1: b0<-a2, b1<-a2, b2<-a0 (weights .1 .1 .8)
//   step 2: c0<-b2, c1<-b0, c2 re-seeded (weights .5 .2 .3)
std::unique_ptr<FixedLagSmoother> HandMade(int lag) {
  auto s = *FixedLagSmoother::Create(Lag(lag));
  s->Record(Row({0, 1, 2}), Vec({.2, .3, .5}), {-1, -1, -1});
  s->Record(Row({10, 11, 12}), Vec({.1, .1, .8}), {2, 2, 0});
  s->Record(Row({20, 21, 22}), Vec({.5, .2, .3}), {2, 0, -1});
  return s;
}

TEST(FixedLagSmootherTest, CarriesTheLastWeightsDownTheAncestry) {
  const auto s = HandMade(2);
  ASSERT_EQ(s->size(), 3);
  // Back 0: the last step's own weights.
  EXPECT_TRUE(s->SmoothedWeights(0).isApprox(Vec({.5, .2, .3})));
  // Back 1: c0 (.5) -> b2, c1 (.2) -> b0; c2's .3 has no ancestor and goes.
  EXPECT_TRUE(s->SmoothedWeights(1).isApprox(Vec({.2 / .7, 0, .5 / .7})))
      << s->SmoothedWeights(1).transpose();
  // Back 2: b2 -> a0, b0 -> a2.
  EXPECT_TRUE(s->SmoothedWeights(2).isApprox(Vec({.5 / .7, 0, .2 / .7})))
      << s->SmoothedWeights(2).transpose();
  EXPECT_EQ(s->Particles(2)(0, 2), 2);
  EXPECT_EQ(s->Particles(0)(0, 1), 21);
}

TEST(FixedLagSmootherTest, KeepsLagPlusOneStepsAndForgetsOnClear) {
  auto s = HandMade(1);
  EXPECT_EQ(s->size(), 2);
  EXPECT_EQ(s->Particles(1)(0, 0), 10);  // step 0 has gone
  s->Clear();
  EXPECT_EQ(s->size(), 0);
}

TEST(FixedLagSmootherTest, AllLineagesCutGivesTheStepsOwnWeights) {
  auto s = *FixedLagSmoother::Create(Lag(1));
  s->Record(Row({0, 1}), Vec({.25, .75}), {-1, -1});
  s->Record(Row({5, 6}), Vec({.5, .5}), {-1, 7});  // 7: out of range
  EXPECT_TRUE(s->SmoothedWeights(1).isApprox(Vec({.25, .75})));
}

TEST(FixedLagSmootherTest, ParticleCountMayChangeBetweenSteps) {
  auto s = *FixedLagSmoother::Create(Lag(1));
  s->Record(Row({0, 1, 2, 3}), Vec({.25, .25, .25, .25}), {-1, -1, -1, -1});
  s->Record(Row({5, 6}), Vec({.4, .6}), {3, 3});
  EXPECT_TRUE(s->SmoothedWeights(1).isApprox(Vec({0, 0, 0, 1})));
}

// A random walk of one coordinate (sigma 1) and, in row 1, of an angle.
FixedLagSmoother::Options Backward(int lag) {
  FixedLagSmoother::Options o = Lag(lag);
  o.method = FixedLagSmoother::Method::kBackward;
  o.transition.rows = {0, 1};
  o.transition.predict = Eigen::Matrix2d::Identity();
  o.transition.offset = Eigen::Vector2d::Zero();
  o.transition.sigma = Eigen::Vector2d::Ones();
  o.transition.angle = {false, true};
  return o;
}

// Backward smoothing by hand: w_s(j) f(x' | x_j) / sum_l w_s(l) f(x' | x_l)
// for one later particle x'; every earlier particle gets weight, ancestor or
// not, and angles are compared modulo 2 pi.
TEST(FixedLagSmootherTest, BackwardWeighsEveryEarlierParticleByTheDensity) {
  auto s = *FixedLagSmoother::Create(Backward(1));
  Eigen::MatrixXd earlier(2, 2);
  earlier << 0, 10,  //
      3.1, -3.1;
  s->Record(earlier, Vec({.25, .75}), {-1, -1});
  Eigen::MatrixXd later(2, 1);
  later << 4, -3.1;  // the angle: 0.083 from 3.1 (across pi), 0 from -3.1
  s->Record(later, Vec({1}), {0});  // the ancestor does not matter here
  const double d0 = 4 * 4 + std::pow(2 * std::numbers::pi - 6.2, 2);
  const double d1 = 6 * 6;
  const double a = .25 * std::exp(-0.5 * d0), b = .75 * std::exp(-0.5 * d1);
  EXPECT_TRUE(s->SmoothedWeights(1).isApprox(Vec({a / (a + b), b / (a + b)})))
      << s->SmoothedWeights(1).transpose();
  // Equidistant: the earlier weights come back.
  later << 5, 0;
  s->Clear();
  earlier.row(1).setZero();
  s->Record(earlier, Vec({.25, .75}), {-1, -1});
  s->Record(later, Vec({1}), {-1});
  EXPECT_TRUE(s->SmoothedWeights(1).isApprox(Vec({.25, .75})));
}

TEST(FixedLagSmootherTest, BackwardNeedsATransition) {
  FixedLagSmoother::Options o = Backward(2);
  o.transition.sigma[1] = 0;
  EXPECT_FALSE(FixedLagSmoother::Create(o).ok());
  o.transition.rows.clear();
  EXPECT_FALSE(FixedLagSmoother::Create(o).ok());
}

TEST(FixedLagSmootherTest, RefusesALagOutOfRange) {
  EXPECT_FALSE(FixedLagSmoother::Create(Lag(-1)).ok());
  EXPECT_FALSE(
      FixedLagSmoother::Create(Lag(FixedLagSmoother::kMaxLag + 1)).ok());
  EXPECT_TRUE(FixedLagSmoother::Create(Lag(0)).ok());
}

std::unique_ptr<TrackingSession> Session(int lag) {
  SessionConfig c = Data().config;
  c.smoothing_lag = lag;
  return *TrackingSession::Create(c, Data().background);
}

// The hook the smoother relies on: after a step that does not predict, each
// particle is the particle its ancestor index names (re-draws included), and
// a re-seeded one has none.
TEST(FixedLagSmootherTest, FilterAncestorsNameTheParticlesDrawnFrom) {
  const Fixture& d = Data();
  SessionConfig c = d.config;
  const Camera camera = *Camera::Create(c.camera);
  auto extractor = *EvidenceExtractor::Create(
      c.evidence,
      *EvidenceExtractor::LearnBackground(
          c.evidence, d.background, cv::Size(camera.width(), camera.height())));
  auto filter = *ParticleFilter::Create(c.filter, c.model, camera,
                                        c.evidence.render_scale);
  ASSERT_TRUE(filter->InitFromJoints(*c.initial_pose).ok());
  JpegDecoder decoder(c.jpeg);
  int redrawn_steps = 0;
  for (int f = 0; f < 8; ++f) {
    const ImageEvidence e = *extractor->Extract(
        *decoder.Decode(d.jpeg[f], {}, c.evidence.reduction));
    const Eigen::MatrixXd before = filter->particles();
    if (f == 6) filter->RequestReseed(0.3);
    const Estimate est = filter->Step(e, f % 2 == 0 ? 0 : 1);
    redrawn_steps += est.extra_rounds > 0;
    const std::vector<int>& a = filter->ancestors();
    ASSERT_EQ(static_cast<int>(a.size()), c.filter.num_particles);
    int reseeded = 0;
    for (int i = 0; i < c.filter.num_particles; ++i) {
      if (a[i] < 0) {
        ++reseeded;
        continue;
      }
      ASSERT_LT(a[i], before.cols());
      if (f % 2 == 0) {
        EXPECT_TRUE(filter->particles().col(i) == before.col(a[i]))
            << "frame " << f << " particle " << i;
      }
    }
    EXPECT_EQ(reseeded, est.particles_reseeded) << "frame " << f;
  }
  EXPECT_GT(redrawn_steps, 0);  // the re-draw path was exercised
}

TEST(FixedLagSmootherTest, LagZeroIsTheFilterAndHoldsNothing) {
  auto plain = Session(0);
  for (int f = 0; f < 10; ++f) {
    const FrameResult r = *plain->ProcessJpeg(f, Data().jpeg[f]);
    EXPECT_EQ(r.lag_frames, 0);
    EXPECT_TRUE(plain->TakeSmoothed().empty());
  }
  EXPECT_TRUE(plain->FlushSmoothed().empty());
}

TEST(FixedLagSmootherTest, EveryFrameIsAnsweredOnceInOrderAndTheFilterIsUnchanged) {
  constexpr int kLag = 4, kFrames = 20;
  auto plain = Session(0);
  auto smoothed = Session(kLag);
  std::vector<FrameResult> live, answers;
  for (int f = 0; f < kFrames; ++f) {
    if (f == 7) continue;  // a gap: frame 8 is two steps
    const FrameResult p = *plain->ProcessJpeg(f, Data().jpeg[f]);
    const FrameResult s = *smoothed->ProcessJpeg(f, Data().jpeg[f]);
    // The filter runs the same with a lag: its own answers do not change.
    EXPECT_TRUE(p.estimate.joints == s.estimate.joints) << f;
    live.push_back(p);
    for (FrameResult& r : smoothed->TakeSmoothed()) answers.push_back(r);
    // Frame t is answered once frame t + K has been tracked.
    EXPECT_EQ(answers.size(), live.size() > kLag ? live.size() - kLag : 0);
  }
  // A refused frame neither answers nor disturbs the held ones.
  EXPECT_FALSE(smoothed->ProcessJpeg(kFrames, "not a JPEG").ok());
  EXPECT_TRUE(smoothed->TakeSmoothed().empty());
  for (FrameResult& r : smoothed->FlushSmoothed()) answers.push_back(r);
  EXPECT_TRUE(smoothed->FlushSmoothed().empty());
  ASSERT_EQ(answers.size(), live.size());
  bool any_differs = false;
  for (std::size_t k = 0; k < answers.size(); ++k) {
    EXPECT_EQ(answers[k].frame_index, live[k].frame_index);
    const int expected_lag =
        std::min<int>(kLag, static_cast<int>(answers.size() - 1 - k));
    EXPECT_EQ(answers[k].lag_frames, expected_lag) << k;
    // The frame's own stats and verdict go with its answer.
    EXPECT_EQ(answers[k].estimate.particles_evaluated,
              live[k].estimate.particles_evaluated);
    EXPECT_EQ(answers[k].quality.confidence, live[k].quality.confidence);
    if (expected_lag == 0) {
      // The last frame has nothing after it: its answer is the filter's.
      EXPECT_TRUE(answers[k].estimate.joints.isApprox(live[k].estimate.joints,
                                                      1e-12));
    } else {
      any_differs |= !answers[k].estimate.joints.isApprox(
          live[k].estimate.joints, 1e-9);
    }
    EXPECT_TRUE(answers[k].estimate.joints.allFinite());
  }
  EXPECT_TRUE(any_differs);  // smoothing changed something
}

// Every answer of `session` over the test video's first `frames` frames but
// `skipped`, in order.
std::vector<FrameResult> AnswersOf(TrackingSession& session, int frames,
                                   int skipped) {
  std::vector<FrameResult> answers;
  for (int f = 0; f < frames; ++f) {
    if (f == skipped) continue;
    absl::StatusOr<FrameResult> live = session.ProcessJpeg(f, Data().jpeg[f]);
    EXPECT_TRUE(live.ok()) << f;
    if (live.ok() && session.smoothing_lag() == 0) answers.push_back(*live);
    for (FrameResult& r : session.TakeSmoothed()) answers.push_back(r);
  }
  for (FrameResult& r : session.FlushSmoothed()) answers.push_back(r);
  return answers;
}

Joints PelvisRelative(const Joints& j) { return j.colwise() - j.col(0); }

// The averaged answer of frame t is the mean, about the pelvis, of the
// smoothed poses of the consecutive frames up to K either side, each given the
// frames tracked when t's answer was made (frame s given those frames is what
// a session with the lag that reaches them answers for s without the
// average), placed on t's own smoothed pelvis; the window never crosses a gap
// in the frame indices and is as wide on both sides.
TEST(FixedLagSmootherTest, TheAverageIsTheCentredMeanOfTheWindowsPoses) {
  constexpr int kLag = 3, kFrames = 16, kSkipped = 7;
  std::vector<std::vector<FrameResult>> own(kLag + 1);  // by lag, no average
  for (int lag = 0; lag <= kLag; ++lag) {  // lag 0: the filter's answers
    SessionConfig c = Data().config;
    c.smoothing_lag = lag;
    c.smoothing_average = false;
    own[lag] = AnswersOf(**TrackingSession::Create(c, Data().background),
                         kFrames, kSkipped);
  }
  SessionConfig c = Data().config;
  c.smoothing_lag = kLag;
  ASSERT_TRUE(c.smoothing_average);  // the default
  const std::vector<FrameResult> averaged =
      AnswersOf(**TrackingSession::Create(c, Data().background), kFrames,
                kSkipped);
  const int n = static_cast<int>(averaged.size());
  ASSERT_EQ(n, kFrames - 1);
  const auto consecutive = [&](int p, int q) {  // positions p <= q
    return own[0][q].frame_index - own[0][p].frame_index == q - p;
  };
  for (int p = 0; p < n; ++p) {
    const int seen = std::min(p + kLag, n - 1);  // the last position tracked
    int half = 0;
    while (half < kLag && p - half - 1 >= 0 && p + half + 1 <= seen &&
           consecutive(p - half - 1, p + half + 1))
      ++half;
    Joints sum = Joints::Zero();
    for (int q = p - half; q <= p + half; ++q) {
      const int lag = q <= p ? std::min(kLag, n - 1 - q) : seen - q;
      sum += PelvisRelative(own[lag][q].estimate.joints);
    }
    const Joints& centre = own[std::min(kLag, n - 1 - p)][p].estimate.joints;
    const Joints expected =
        (sum / (2 * half + 1)).colwise() + centre.col(0);
    EXPECT_TRUE(averaged[p].estimate.joints.isApprox(expected, 1e-9))
        << "position " << p << " (frame " << averaged[p].frame_index
        << "), half-width " << half;
    EXPECT_EQ(averaged[p].estimate.state.root, own[std::min(kLag, n - 1 - p)][p]
                                                   .estimate.state.root);
  }
  // Frames 6 and 8 border the gap: 6 has no later neighbour in its run.
  EXPECT_TRUE(averaged[6].estimate.joints.isApprox(
      own[kLag][6].estimate.joints, 1e-12));
}

TEST(FixedLagSmootherTest, BackwardSessionAnswersEveryFrameAndStaysFinite) {
  SessionConfig c = Data().config;
  c.smoothing_lag = 3;
  c.smoothing_method = FixedLagSmoother::Method::kBackward;
  auto session = *TrackingSession::Create(c, Data().background);
  std::vector<FrameResult> answers;
  for (int f = 0; f < 12; ++f) {
    ASSERT_TRUE(session->ProcessJpeg(f, Data().jpeg[f]).ok());
    for (FrameResult& r : session->TakeSmoothed()) answers.push_back(r);
  }
  for (FrameResult& r : session->FlushSmoothed()) answers.push_back(r);
  ASSERT_EQ(answers.size(), 12u);
  for (std::size_t k = 0; k < answers.size(); ++k) {
    EXPECT_EQ(answers[k].frame_index, static_cast<int64_t>(k));
    EXPECT_TRUE(answers[k].estimate.joints.allFinite()) << k;
  }
}

TEST(FixedLagSmootherTest, SessionRefusesABadLag) {
  SessionConfig c = Data().config;
  c.smoothing_lag = FixedLagSmoother::kMaxLag + 1;
  EXPECT_FALSE(TrackingSession::Create(c, Data().background).ok());
}

}  // namespace
}  // namespace posestream::core
