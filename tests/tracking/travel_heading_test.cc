#include "core/tracking/travel_heading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/support/random.h"

namespace posestream::core {
namespace {

constexpr double kPi = std::numbers::pi;

// One gap-free run of a walker on a curving path at `speed` mm/frame whose
// heading is the direction of travel minus pi/2 (the body's forward axis is
// its y axis), plus `heading_noise` rad, or an unrelated turning heading.
std::vector<PoseState> Walk(int frames, double speed, double heading_noise,
                            bool faces_travel, uint64_t seed) {
  Rng rng(seed);
  std::vector<PoseState> states(frames);
  Eigen::Vector2d position(0, 0);
  for (int f = 0; f < frames; ++f) {
    const double direction = 0.004 * f;  // a wide circle
    position += speed * Eigen::Vector2d(std::cos(direction),
                                        std::sin(direction));
    states[f].root = Eigen::Vector3d(position.x(), position.y(), 900);
    states[f].orientation.z() =
        faces_travel ? WrapAngle(direction - kPi / 2 +
                                 heading_noise * rng.Normal())
                     : WrapAngle(0.03 * f);
  }
  return states;
}

std::vector<std::vector<int>> OneRun(int frames) {
  std::vector<int> run(frames);
  for (int f = 0; f < frames; ++f) run[f] = f;
  return {run};
}

TEST(TravelHeadingTest, LearnsThatAWalkerFacesWhereTheyGo) {
  Dynamics dyn;
  dyn.speed = 20;
  LearnTravelHeading(OneRun(1200), Walk(1200, 20, 0.1, true, 3), &dyn);
  EXPECT_NEAR(dyn.travel_heading_offset, kPi / 2, 0.02);
  EXPECT_GT(dyn.travel_heading_agreement, 0.98);
}

TEST(TravelHeadingTest, AHeadingUnrelatedToTravelAgreesLittle) {
  Dynamics dyn;
  dyn.speed = 20;
  LearnTravelHeading(OneRun(1200), Walk(1200, 20, 0, false, 4), &dyn);
  EXPECT_LT(dyn.travel_heading_agreement, 0.3);
}

TEST(TravelHeadingTest, StandingStillTeachesNothing) {
  Dynamics dyn;
  dyn.speed = 20;
  LearnTravelHeading(OneRun(600), Walk(600, 0.5, 0.1, true, 5), &dyn);
  EXPECT_EQ(dyn.travel_heading_agreement, 0);
  EXPECT_EQ(dyn.travel_heading_offset, 0);
}

Dynamics Walker() {
  Dynamics dyn;
  dyn.speed = 20;
  dyn.travel_heading_offset = kPi / 2;
  dyn.travel_heading_agreement = 1;
  return dyn;
}

TEST(TravelHeadingTest, TurnsPartOfTheWayAndLessWhenSlow) {
  const Dynamics dyn = Walker();
  const TravelPull half{.gain = 0.5};
  // Travelling along -x means facing pi / 2; from heading 0 that is a
  // quarter turn to the left.
  const Eigen::Vector2d along_minus_x(-20, 0);
  EXPECT_NEAR(TurnTowardTravel(0, along_minus_x, dyn, half), kPi / 4, 1e-12);
  EXPECT_NEAR(TurnTowardTravel(0, along_minus_x / 4, dyn, half), kPi / 16,
              1e-12);
  EXPECT_NEAR(TurnTowardTravel(0, along_minus_x * 3, dyn, half), kPi / 4,
              1e-12);  // no more than the full gain when fast
  // The short way round: from 3 rad to -pi + 0.2 rad is +0.34 rad.
  const double target = WrapAngle(kPi + 0.2);
  const Eigen::Vector2d v(20 * std::cos(target + kPi / 2),
                          20 * std::sin(target + kPi / 2));
  const TravelPull all{.gain = 1};
  EXPECT_NEAR(TurnTowardTravel(3.0, v, dyn, all), WrapAngle(target - 3.0),
              1e-12);
  EXPECT_GT(TurnTowardTravel(3.0, v, dyn, all), 0);
}

TEST(TravelHeadingTest, LeavesSmallDisagreementsToTheImage) {
  const Dynamics dyn = Walker();
  const TravelPull pull{.gain = 0.5, .dead_zone_rad = 0.3};
  const Eigen::Vector2d along_minus_x(-20, 0);  // facing pi / 2
  EXPECT_EQ(TurnTowardTravel(kPi / 2 - 0.29, along_minus_x, dyn, pull), 0);
  EXPECT_EQ(TurnTowardTravel(kPi / 2 + 0.29, along_minus_x, dyn, pull), 0);
  // Beyond the zone, the part outside it, either way.
  EXPECT_NEAR(TurnTowardTravel(kPi / 2 - 1.3, along_minus_x, dyn, pull), 0.5,
              1e-12);
  EXPECT_NEAR(TurnTowardTravel(kPi / 2 + 1.3, along_minus_x, dyn, pull), -0.5,
              1e-12);
}

TEST(TravelHeadingTest, NoTurnWithoutGainAgreementOrMotion) {
  Dynamics dyn = Walker();
  const Eigen::Vector2d v(-20, 0);
  EXPECT_EQ(TurnTowardTravel(0, v, dyn, TravelPull{.gain = 0}), 0);
  const TravelPull half{.gain = 0.5};
  EXPECT_EQ(TurnTowardTravel(0, Eigen::Vector2d::Zero(), dyn, half), 0);
  dyn.travel_heading_agreement = 0.5;  // e.g. a model of older training
  EXPECT_EQ(TurnTowardTravel(0, v, dyn, half), 0);
}

}  // namespace
}  // namespace posestream::core
