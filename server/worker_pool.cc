#include "server/worker_pool.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace posestream::server {
namespace {

// A share's use below this (seconds, decayed) is forgotten once it has nothing
// queued or running: it would lose every comparison to no other share anyway.
constexpr double kForgottenS = 1e-4;

}  // namespace

WorkerPool::WorkerPool(const Options& options) : options_(options) {
  for (int i = 0; i < std::max(1, options.threads); ++i) {
    threads_.emplace_back([this] {
      // Raising one's own nice value needs no privilege; if it fails anyway
      // the pool still works, only at normal priority.
      if (options_.nice > 0)
        setpriority(PRIO_PROCESS, gettid(), std::min(options_.nice, 19));
      Loop();
    });
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::Submit(std::string_view share, std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = shares_.find(share);
    if (it == shares_.end()) it = shares_.emplace(std::string(share), Share{}).first;
    it->second.tasks.emplace_back(next_seq_++, std::move(task));
    ++queued_;
  }
  cv_.notify_one();
}

double WorkerPool::UsedAt(const Share& share, Clock::time_point now) const {
  if (share.used_s == 0) return 0;
  const double age_s =
      std::chrono::duration<double>(now - share.used_at).count();
  return share.used_s * std::exp(-std::max(0.0, age_s) / options_.memory_s);
}

std::map<std::string, WorkerPool::Share, std::less<>>::iterator
WorkerPool::Next(Clock::time_point now) {
  auto best = shares_.end();
  double best_used = std::numeric_limits<double>::infinity();
  for (auto it = shares_.begin(); it != shares_.end();) {
    Share& s = it->second;
    const double used = UsedAt(s, now);
    if (s.tasks.empty()) {
      if (s.running == 0 && used < kForgottenS) {
        it = shares_.erase(it);
      } else {
        ++it;
      }
      continue;
    }
    // Least use first; between equals (new shares), the oldest task.
    if (used < best_used ||
        (used == best_used && s.tasks.front().first <
                                  best->second.tasks.front().first)) {
      best = it;
      best_used = used;
    }
    ++it;
  }
  return best;
}

void WorkerPool::Loop() {
  for (;;) {
    std::function<void()> task;
    std::string share;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || queued_ > 0; });
      if (queued_ == 0) return;
      const auto it = Next(Clock::now());
      share = it->first;
      task = std::move(it->second.tasks.front().second);
      it->second.tasks.pop_front();
      ++it->second.running;
      --queued_;
    }
    const Clock::time_point start = Clock::now();
    task();
    const Clock::time_point end = Clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    Share& s = shares_[share];  // kept while running
    s.used_s = UsedAt(s, end) + std::chrono::duration<double>(end - start).count();
    s.used_at = end;
    --s.running;
  }
}

}  // namespace posestream::server
