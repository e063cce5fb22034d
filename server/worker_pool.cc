#include "server/worker_pool.h"

#include <sys/resource.h>
#include <time.h>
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
// A share using less than this part of a thread (and nothing queued) is not
// counted among the shares the threads are divided by.
constexpr double kActiveRate = 0.01;
// How long a thread that sees queued tasks but none for its set waits before
// it looks again: use decays, so a share may cross its part without an event.
constexpr std::chrono::milliseconds kRecheck{2};
// A share is over its part above this multiple of an equal split.
constexpr double kOverShareMargin = 1.5;

thread_local bool on_over_share_thread = false;

// CPU time of the calling thread: what a task costs is its own CPU, not the
// time it waited for a core while other threads ran.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

WorkerPool::WorkerPool(const Options& options) : options_(options) {
  const int sets = options.over_share_nice > 0 ? 2 : 1;
  for (int set = 0; set < sets; ++set) {
    const bool over_share = set == 1;
    const int nice = over_share ? options.over_share_nice : options.nice;
    for (int i = 0; i < size(); ++i) {
      threads_.emplace_back([this, nice, over_share] {
        // Raising one's own nice value needs no privilege; if it fails anyway
        // the pool still works, only at normal priority.
        if (nice > 0) setpriority(PRIO_PROCESS, gettid(), std::min(nice, 19));
        on_over_share_thread = over_share;
        Loop(over_share);
      });
    }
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

bool WorkerPool::OnOverShareThread() { return on_over_share_thread; }

uint64_t WorkerPool::over_share_tasks() const {
  std::lock_guard<std::mutex> lock(mu_);
  return over_share_tasks_;
}

void WorkerPool::Submit(std::string_view share, std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = shares_.find(share);
    if (it == shares_.end())
      it = shares_.emplace(std::string(share), Share{}).first;
    it->second.tasks.emplace_back(next_seq_++, std::move(task));
    ++queued_;
  }
  // Either set may be the one to run it.
  cv_.notify_all();
}

double WorkerPool::UsedAt(const Share& share, Clock::time_point now) const {
  if (share.used_s == 0) return 0;
  const double age_s =
      std::chrono::duration<double>(now - share.used_at).count();
  return share.used_s * std::exp(-std::max(0.0, age_s) / options_.memory_s);
}

std::map<std::string, WorkerPool::Share, std::less<>>::iterator
WorkerPool::Next(Clock::time_point now, bool over_share, bool* divided_out) {
  // Forget idle shares, and count those the threads are divided by.
  int active = 0;
  double used_by_all = 0;
  for (auto it = shares_.begin(); it != shares_.end();) {
    const Share& s = it->second;
    const double used = UsedAt(s, now);
    if (s.tasks.empty() && s.running == 0 && used < kForgottenS) {
      it = shares_.erase(it);
      continue;
    }
    if (!s.tasks.empty() || s.running > 0 ||
        used >= kActiveRate * options_.memory_s)
      ++active;
    used_by_all += used;
    ++it;
  }
  const bool divided = options_.over_share_nice > 0 && active > 1;
  *divided_out = divided;
  // A share's part: an equal split of what the threads did lately, with a
  // margin so that shares asking for about the same do not take turns
  // at low priority. The threads' count would be the wrong whole: a frame
  // also costs gRPC's, the look-ahead's and the kernel's CPU, so the cores
  // are full long before the workers' own time reaches it.
  const double part_s = kOverShareMargin * used_by_all / std::max(1, active);
  auto best = shares_.end();
  double best_used = std::numeric_limits<double>::infinity();
  for (auto it = shares_.begin(); it != shares_.end(); ++it) {
    const Share& s = it->second;
    if (s.tasks.empty()) continue;
    const double used = UsedAt(s, now);
    // Undivided, everything runs on the normal set.
    const bool over = divided && used > part_s;
    if (over != over_share) continue;
    // Least use first; between equals (new shares), the oldest task.
    if (used < best_used ||
        (used == best_used &&
         s.tasks.front().first < best->second.tasks.front().first)) {
      best = it;
      best_used = used;
    }
  }
  return best;
}

void WorkerPool::Loop(bool over_share) {
  for (;;) {
    std::function<void()> task;
    std::string share;
    {
      std::unique_lock<std::mutex> lock(mu_);
      auto it = shares_.end();
      for (;;) {
        if (queued_ == 0) {
          if (stopping_) return;
          cv_.wait(lock);
          continue;
        }
        bool divided = false;
        it = Next(Clock::now(), over_share, &divided);
        if (it != shares_.end()) break;
        // Queued, but not for this set. Undivided, only a Submit can change
        // that; divided, use decays, so a share may cross its part unseen.
        if (divided) {
          cv_.wait_for(lock, kRecheck);
        } else {
          cv_.wait(lock);
        }
      }
      share = it->first;
      task = std::move(it->second.tasks.front().second);
      it->second.tasks.pop_front();
      ++it->second.running;
      --queued_;
      if (over_share) ++over_share_tasks_;
    }
    const double start_cpu = ThreadCpuSeconds();
    task();
    const double cost_s = ThreadCpuSeconds() - start_cpu;
    const Clock::time_point end = Clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    Share& s = shares_[share];  // kept while running
    s.used_s = UsedAt(s, end) + cost_s;
    s.used_at = end;
    --s.running;
    // A thread of the other set may be waiting with no timeout for work of
    // its own; at shutdown it must see that there is none left.
    if (stopping_ && queued_ == 0) cv_.notify_all();
  }
}

}  // namespace posestream::server
