#include "server/delayed_calls.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

namespace posestream::server {
namespace {

using std::chrono::milliseconds;
using Clock = DelayedCalls::Clock;

TEST(DelayedCallsTest, RunsEachCallNoSoonerThanItsTimeAndInTimeOrder) {
  DelayedCalls delayed;
  std::mutex mu;
  std::vector<int> order;
  std::vector<Clock::time_point> ran(3);
  const Clock::time_point start = Clock::now();
  const std::vector<milliseconds> due = {milliseconds(150), milliseconds(50),
                                         milliseconds(100)};
  std::atomic<int> done{0};
  for (int i = 0; i < 3; ++i) {
    delayed.At(start + due[i], [&, i] {
      std::lock_guard<std::mutex> lock(mu);
      order.push_back(i);
      ran[i] = Clock::now();
      ++done;
    });
  }
  while (done < 3) std::this_thread::sleep_for(milliseconds(5));
  EXPECT_EQ(order, (std::vector<int>{1, 2, 0}));
  for (int i = 0; i < 3; ++i) EXPECT_GE(ran[i], start + due[i]) << i;
  EXPECT_EQ(delayed.waiting(), 0);
}

TEST(DelayedCallsTest, FlushRunsWhatWaitsAndWhatComesAtOnce) {
  DelayedCalls delayed;
  std::atomic<int> done{0};
  const Clock::time_point far = Clock::now() + std::chrono::hours(1);
  delayed.At(far, [&] { ++done; });
  // A callback may schedule another; after Flush it runs at once too.
  delayed.At(far, [&] { delayed.At(far, [&] { ++done; }); });
  EXPECT_EQ(delayed.waiting(), 2);
  const Clock::time_point start = Clock::now();
  delayed.Flush();
  while (done < 2 && Clock::now() < start + std::chrono::seconds(30))
    std::this_thread::sleep_for(milliseconds(1));
  EXPECT_EQ(done, 2);
  delayed.At(far, [&] { ++done; });
  while (done < 3 && Clock::now() < start + std::chrono::seconds(30))
    std::this_thread::sleep_for(milliseconds(1));
  EXPECT_EQ(done, 3);
}

// A drain waits for idle() before the transport stops: a callback taken off
// the queue but still running is not idle yet (the waiting count says 0).
TEST(DelayedCallsTest, IdleOnlyOnceTheRunningCallbackReturns) {
  DelayedCalls delayed;
  EXPECT_TRUE(delayed.idle());
  std::atomic<bool> started{false}, release{false};
  delayed.At(Clock::now(), [&] {
    started = true;
    while (!release) std::this_thread::sleep_for(milliseconds(1));
  });
  const Clock::time_point start = Clock::now();
  while (!started && Clock::now() < start + std::chrono::seconds(30))
    std::this_thread::sleep_for(milliseconds(1));
  ASSERT_TRUE(started);
  EXPECT_EQ(delayed.waiting(), 0);
  EXPECT_FALSE(delayed.idle());
  release = true;
  while (!delayed.idle() && Clock::now() < start + std::chrono::seconds(30))
    std::this_thread::sleep_for(milliseconds(1));
  EXPECT_TRUE(delayed.idle());
}

TEST(DelayedCallsTest, DestructionRunsWhatWaits) {
  std::atomic<int> done{0};
  {
    DelayedCalls delayed;
    for (int i = 0; i < 5; ++i)
      delayed.At(Clock::now() + std::chrono::hours(1), [&] { ++done; });
  }
  EXPECT_EQ(done, 5);
}

}  // namespace
}  // namespace posestream::server
