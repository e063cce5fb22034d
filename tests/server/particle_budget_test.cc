#include "server/particle_budget.h"

#include <gtest/gtest.h>

namespace posestream::server {
namespace {

ParticleBudget::Options Budget(double ms) {
  ParticleBudget::Options o;
  o.frame_budget_ms = ms;
  o.min_particles = 100;
  return o;
}

TEST(ParticleBudgetTest, ShedsWhileLateDownToTheFloorAndRecoversWhenInTime) {
  ParticleBudget b(Budget(16), 500);
  EXPECT_EQ(b.cap(), 500);
  EXPECT_EQ(b.AfterFrame(10), 500);  // within the budget, not below 0.35 of it
  EXPECT_EQ(b.AfterFrame(20), 350);  // late: 0.7 of the cap
  int cap = 350;
  for (int i = 0; i < 20; ++i) cap = b.AfterFrame(40);
  EXPECT_EQ(cap, 100);  // never below the floor
  for (int i = 0; i < 200; ++i) cap = b.AfterFrame(2);
  EXPECT_EQ(cap, 500);  // back to the session's own count, never above
}

TEST(ParticleBudgetTest, FarBehindShedsByTheBudgetsShareOfTheLatency) {
  ParticleBudget b(Budget(16), 500);
  EXPECT_EQ(b.AfterFrame(64), 125);  // 16 / 64 of the cap, below 0.7
  EXPECT_EQ(b.AfterFrame(5), 127);   // in time: back by 1 %, at least 1
}

TEST(ParticleBudgetTest, StartsWhereItIsToldWithinTheFloorAndTheCount) {
  ParticleBudget b(Budget(16), 500);
  b.StartAt(240);
  EXPECT_EQ(b.cap(), 240);
  b.StartAt(10);
  EXPECT_EQ(b.cap(), 100);
  b.StartAt(9000);
  EXPECT_EQ(b.cap(), 500);
}

TEST(ParticleBudgetTest, OffNeverSheds) {
  ParticleBudget b(Budget(0), 500);
  EXPECT_EQ(b.AfterFrame(1e6), 500);
}

TEST(ParticleBudgetTest, AFloorAboveTheCountIsTheCount) {
  ParticleBudget b(Budget(16), 60);
  EXPECT_EQ(b.AfterFrame(100), 60);
}

TEST(ParticleBudgetTest, RefusesBadOptions) {
  EXPECT_TRUE(Budget(16).Validate().ok());
  EXPECT_FALSE(Budget(-1).Validate().ok());
  ParticleBudget::Options o = Budget(16);
  o.min_particles = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = Budget(16);
  o.shed_factor = 1;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace posestream::server
