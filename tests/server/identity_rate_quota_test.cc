// The per-identity rate quota (frames, creations) as a token bucket, on a clock
// the test sets.
#include "server/identity_rate_quota.h"

#include <gtest/gtest.h>

namespace posestream::server {
namespace {

using Clock = IdentityRateQuota::Clock;
using std::chrono::milliseconds;

int Taken(IdentityRateQuota& q, const std::string& who, int tries,
          Clock::time_point at) {
  int taken = 0;
  for (int i = 0; i < tries; ++i) taken += q.TryTake(who, at);
  return taken;
}

TEST(IdentityRateQuotaTest, ABurstThenTheRate) {
  IdentityRateQuota q({.per_second = 10, .burst = 5});
  const Clock::time_point t0 = Clock::now();
  EXPECT_EQ(Taken(q, "alice", 20, t0), 5);  // the burst, then nothing
  EXPECT_EQ(Taken(q, "alice", 20, t0 + milliseconds(300)), 3);
  EXPECT_EQ(Taken(q, "alice", 20, t0 + milliseconds(10300)), 5);  // full
}

TEST(IdentityRateQuotaTest, IdentitiesHaveBucketsOfTheirOwn) {
  IdentityRateQuota q({.per_second = 10, .burst = 5});
  const Clock::time_point t0 = Clock::now();
  EXPECT_EQ(Taken(q, "alice", 100, t0), 5);
  EXPECT_EQ(Taken(q, "bob", 100, t0), 5);  // alice's flood took none of his
}

TEST(IdentityRateQuotaTest, TheBurstDefaultsToOneSecondsWorth) {
  IdentityRateQuota q({.per_second = 30});
  EXPECT_EQ(Taken(q, "alice", 100, Clock::now()), 30);
}

TEST(IdentityRateQuotaTest, TheAnonymousIdentityAndAZeroRateHaveNoQuota) {
  IdentityRateQuota q({.per_second = 1, .burst = 1});
  EXPECT_EQ(Taken(q, "", 100, Clock::now()), 100);
  IdentityRateQuota off({.per_second = 0});
  EXPECT_EQ(Taken(off, "alice", 100, Clock::now()), 100);
}

TEST(IdentityRateQuotaTest, OptionsOutOfRangeAreRefused) {
  EXPECT_TRUE(IdentityRateQuota::Options{}.Validate().ok());
  EXPECT_FALSE((IdentityRateQuota::Options{.per_second = -1}).Validate().ok());
  EXPECT_FALSE((IdentityRateQuota::Options{.burst = -1}).Validate().ok());
  EXPECT_FALSE((IdentityRateQuota::Options{.per_second = 1e9}).Validate().ok());
}

}  // namespace
}  // namespace posestream::server
