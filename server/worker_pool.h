#ifndef POSESTREAM_SERVER_WORKER_POOL_H_
#define POSESTREAM_SERVER_WORKER_POOL_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace posestream::server {

// A fixed set of threads taking tasks from fair shares. Each task belongs to a
// share (the server's: the identity that owns the session); a free thread
// takes the oldest task of the share that has had the least of the threads'
// time lately (time in a task, decayed with `Options::memory_s`). So an
// identity that asks for less than its part of the cores is served as soon as
// a thread is free, however many frames another identity keeps queued: one
// identity cannot starve another of the cores, only of its own share. Within a
// share tasks run in arrival order, and each stream has at most one frame
// queued, so a share's sessions are served in turn.
//
// With `Options::over_share_nice` the pool has a second set of threads at
// that nice value, and a share that has used more than its part lately (1.5x
// an equal split among the active shares of what the threads did) runs on
// those only: the kernel
// then gives the cores to the shares within their part first, even against
// a task already running, and the over-share work takes what is left (all of
// it when nobody else is asking).
class WorkerPool {
 public:
  struct Options {
    int threads = 1;
    // Above 0 lowers the threads' scheduling priority (Linux per-thread nice,
    // 1..19): work that may wait, such as creating sessions, then yields the
    // cores to frames.
    int nice = 0;
    // Seconds over which a share's time in tasks is remembered (its weight
    // halves every memory_s * ln 2): long enough that a share's recent use
    // outweighs one frame, short enough that a share that was busy a while
    // ago is not held back now.
    double memory_s = 1.0;
    // Above 0 (up to 19): the nice value of `threads` more threads that run
    // the shares over their part. 0: every share on the same threads.
    int over_share_nice = 0;
  };

  explicit WorkerPool(int threads, int nice = 0)
      : WorkerPool(Options{threads, nice}) {}
  explicit WorkerPool(const Options& options);
  ~WorkerPool();  // finishes the queued tasks, then joins
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // `share` names whose task it is; tasks of one share run in arrival order.
  void Submit(std::string_view share, std::function<void()> task);
  void Submit(std::function<void()> task) { Submit("", std::move(task)); }
  // The threads running shares within their part (the cores the pool is for).
  int size() const { return options_.threads < 1 ? 1 : options_.threads; }
  // True on a thread of an over-share set: work there should not fan out to
  // other threads, which would run at normal priority.
  static bool OnOverShareThread();
  // Tasks run on the over-share threads so far.
  uint64_t over_share_tasks() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Share {
    std::deque<std::pair<uint64_t, std::function<void()>>> tasks;  // seq, task
    double used_s = 0;       // decayed thread-CPU seconds in tasks, as of used_at
    Clock::time_point used_at;
    int running = 0;
  };

  void Loop(bool over_share);
  // Under mu_: the share whose task a thread of the given set runs next, or
  // shares_.end(). `*divided` tells whether the shares are split between the
  // two sets now (only then can a share change sets without a Submit).
  std::map<std::string, Share, std::less<>>::iterator Next(
      Clock::time_point now, bool over_share, bool* divided);
  double UsedAt(const Share& share, Clock::time_point now) const;

  const Options options_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  // Only shares with a task queued or running, or recent use, are kept.
  std::map<std::string, Share, std::less<>> shares_;
  uint64_t queued_ = 0, next_seq_ = 0, over_share_tasks_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_WORKER_POOL_H_
