#include "server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace posestream::server {
namespace {

// Records the order tasks ran in; every task first waits for `gate`, so that
// the test decides when the one thread is free again.
struct Recorder {
  std::mutex mu;
  std::vector<std::string> order;
  std::shared_future<void> gate;

  std::function<void()> Task(std::string name) {
    return [this, name] {
      gate.wait();
      std::lock_guard<std::mutex> lock(mu);
      order.push_back(name);
    };
  }
};

// Uses the calling thread's CPU for `ms` milliseconds: the pool counts a
// task's CPU time, not its wall time.
void Spin(int ms) {
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  volatile uint64_t x = 0;
  while (std::chrono::steady_clock::now() < end) x = x + 1;
}

void WaitUntil(const std::function<bool()>& done) {
  while (!done()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

TEST(WorkerPoolTest, AShareWithLessUseGoesBeforeABusyShareBacklog) {
  std::promise<void> open;
  Recorder r;
  r.gate = open.get_future().share();
  {
    WorkerPool pool(WorkerPool::Options{.threads = 1, .memory_s = 60});
    std::atomic<bool> started = false;
    // The hog's first task holds the only thread for a while, so it has used
    // more of it than anybody when the thread is free again.
    pool.Submit("hog", [&] {
      started = true;
      Spin(30);
      r.gate.wait();
    });
    WaitUntil([&] { return started.load(); });
    for (int i = 0; i < 5; ++i) pool.Submit("hog", r.Task("hog" + std::to_string(i)));
    pool.Submit("steady", r.Task("steady0"));
    open.set_value();
  }  // the destructor runs every queued task
  ASSERT_EQ(r.order.size(), 6u);
  // Arrival order would have put it last; it is first, and the hog's own
  // tasks kept their order.
  EXPECT_EQ(r.order[0], "steady0");
  for (int i = 0; i < 5; ++i) EXPECT_EQ(r.order[1 + i], "hog" + std::to_string(i));
}

TEST(WorkerPoolTest, OneShareRunsInArrivalOrder) {
  std::promise<void> open;
  Recorder r;
  r.gate = open.get_future().share();
  {
    WorkerPool pool(1);
    for (int i = 0; i < 8; ++i) pool.Submit(r.Task(std::to_string(i)));
    open.set_value();
  }
  ASSERT_EQ(r.order.size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.order[i], std::to_string(i));
}

TEST(WorkerPoolTest, NewSharesAreServedOldestTaskFirst) {
  std::promise<void> open;
  Recorder r;
  r.gate = open.get_future().share();
  {
    WorkerPool pool(1);
    std::atomic<bool> started = false;
    pool.Submit("first", [&] {
      started = true;
      r.gate.wait();
    });
    WaitUntil([&] { return started.load(); });
    // Neither has used the thread: the older task goes first.
    pool.Submit("b", r.Task("b"));
    pool.Submit("a", r.Task("a"));
    open.set_value();
  }
  ASSERT_EQ(r.order.size(), 2u);
  EXPECT_EQ(r.order[0], "b");
  EXPECT_EQ(r.order[1], "a");
}

TEST(WorkerPoolTest, UseIsForgottenOverTime) {
  // A share that was busy long ago (many memory_s) is not held back behind a
  // share that is using the thread now.
  std::promise<void> open;
  Recorder r;
  r.gate = open.get_future().share();
  {
    WorkerPool pool(WorkerPool::Options{.threads = 1, .memory_s = 0.01});
    std::promise<void> old_done;
    pool.Submit("old", [&] {
      Spin(40);
      old_done.set_value();
    });
    old_done.get_future().wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // 20 memory_s
    std::atomic<bool> started = false;
    pool.Submit("now", [&] {
      started = true;
      Spin(5);
      r.gate.wait();
    });
    WaitUntil([&] { return started.load(); });
    pool.Submit("now", r.Task("now"));
    pool.Submit("old", r.Task("old"));
    open.set_value();
  }
  ASSERT_EQ(r.order.size(), 2u);
  // "old" used 40 ms, 200 ms ago: about 40 * e^-20 ms now, against the 5 ms
  // "now" has just used.
  EXPECT_EQ(r.order[0], "old");
}

TEST(WorkerPoolTest, AShareOverItsPartRunsOnTheOverShareThreadsOnly) {
  WorkerPool pool(WorkerPool::Options{
      .threads = 1, .memory_s = 1, .over_share_nice = 19});
  std::mutex mu;
  std::vector<std::pair<std::string, bool>> ran;  // share, on an over-share thread
  auto task = [&](std::string name, int spin_ms) {
    return [&, name, spin_ms] {
      Spin(spin_ms);
      std::lock_guard<std::mutex> lock(mu);
      ran.emplace_back(name, WorkerPool::OnOverShareThread());
    };
  };
  std::atomic<int> done = 0;
  // Alone, the hog's part is the whole thread: it stays on the normal set.
  pool.Submit("hog", [&] {
    task("hog", 50)();
    ++done;
  });
  WaitUntil([&] { return done.load() == 1; });
  // With a second share active, the hog is over its part (1.5x an equal
  // split of the use: all of it is the hog's, the light share having used
  // nothing yet) and goes to the over-share thread; the light share stays
  // within its part. The light task holds the one normal thread until the
  // hog's task has run, so that the hog cannot be taken by the normal thread
  // instead, however late the nice over-share thread gets a core on a busy
  // machine (it did, in a CI run); after 20 s it gives up, and the test fails.
  std::promise<void> hog_ran;
  std::shared_future<void> gate = hog_ran.get_future().share();
  pool.Submit("light", [&] {
    gate.wait_for(std::chrono::seconds(20));
    task("light", 1)();
    ++done;
  });
  pool.Submit("hog", [&] {
    task("hog", 1)();
    ++done;
    hog_ran.set_value();
  });
  WaitUntil([&] { return done.load() == 3; });
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_EQ(ran.size(), 3u);
  EXPECT_EQ(ran[0], std::make_pair(std::string("hog"), false));
  for (std::size_t i = 1; i < 3; ++i) {
    // The hog on the over-share thread, the light share on the normal one.
    EXPECT_EQ(ran[i].second, ran[i].first == "hog") << ran[i].first;
  }
  EXPECT_EQ(pool.over_share_tasks(), 1u);
}

}  // namespace
}  // namespace posestream::server
