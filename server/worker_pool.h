#ifndef POSESTREAM_SERVER_WORKER_POOL_H_
#define POSESTREAM_SERVER_WORKER_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace posestream::server {

// A fixed set of threads taking tasks in arrival order. Each stream has at most
// one frame queued, so arrival order serves the streams in turn and no session
// can starve the others.
class WorkerPool {
 public:
  // `nice` above 0 lowers the threads' scheduling priority (Linux per-thread
  // nice, 1..19): work that may wait, such as creating sessions, then yields
  // the cores to frames.
  explicit WorkerPool(int threads, int nice = 0);
  ~WorkerPool();  // finishes the queued tasks, then joins
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void Submit(std::function<void()> task);
  int size() const { return static_cast<int>(threads_.size()); }

 private:
  void Loop();
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_WORKER_POOL_H_
