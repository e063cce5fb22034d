#include "core/concurrency/thread_team.h"

#include <algorithm>

namespace posestream::core {
namespace {

// Indices per hand-out: a few particles' work (a few µs), so that handing out
// costs little and the members finish close together.
constexpr int kChunk = 4;

}  // namespace

ThreadTeam::ThreadTeam(int size) {
  for (int member = 1; member < std::max(1, size); ++member)
    helpers_.emplace_back([this, member] { HelperLoop(member); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void ThreadTeam::Work(int member) {
  for (;;) {
    const int first = next_.fetch_add(kChunk, std::memory_order_relaxed);
    if (first >= count_) return;
    const int last = std::min(count_, first + kChunk);
    for (int i = first; i < last; ++i) (*body_)(member, i);
  }
}

void ThreadTeam::ForEach(int count, int members,
                         const std::function<void(int, int)>& body) {
  members = std::clamp(members, 1, size());
  if (members == 1 || count <= kChunk) {
    for (int i = 0; i < count; ++i) body(0, i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    body_ = &body;
    count_ = count;
    next_.store(0, std::memory_order_relaxed);
    members_ = members;
    finished_ = false;
    ++generation_;
  }
  start_.notify_all();
  Work(0);
  // Every index is handed out; wait only for helpers that took some.
  std::unique_lock<std::mutex> lock(mu_);
  finished_ = true;
  done_.wait(lock, [this] { return active_ == 0; });
  body_ = nullptr;
}

void ThreadTeam::HelperLoop(int member) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      // Too late (the caller took every index) or not needed in this loop.
      if (finished_ || member >= members_) continue;
      ++active_;
    }
    Work(member);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--active_ == 0) done_.notify_one();
    }
  }
}

}  // namespace posestream::core
