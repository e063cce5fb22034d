#ifndef POSESTREAM_CORE_CONCURRENCY_SIDE_TASK_H_
#define POSESTREAM_CORE_CONCURRENCY_SIDE_TASK_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace posestream::core {

// One job at a time on a thread of its own, beside whatever the caller does
// next; Wait() returns when it is done. The thread starts with the first job
// and lives until destruction, so a job costs no thread start.
class SideTask {
 public:
  SideTask() = default;
  ~SideTask();
  SideTask(const SideTask&) = delete;
  SideTask& operator=(const SideTask&) = delete;

  // Starts `job`; the previous one must have been waited for.
  void Start(std::function<void()> job);
  // Returns once the started job (if any) has finished.
  void Wait();

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable wake_, done_;
  std::function<void()> job_;
  bool busy_ = false, stopping_ = false;
  std::thread thread_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_CONCURRENCY_SIDE_TASK_H_
