#ifndef POSESTREAM_CORE_THREAD_TEAM_H_
#define POSESTREAM_CORE_THREAD_TEAM_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace posestream::core {

// A fixed team of threads that runs one function on every member and waits
// for all of them: member 0 is the caller, so a team of 1 starts no thread.
// Made once per filter, so that a step does not pay for starting threads.
class ThreadTeam {
 public:
  explicit ThreadTeam(int size);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }
  // Calls work(member) for member in [0, members) concurrently (members is
  // clamped to 1..size()); returns when all have returned. Not reentrant.
  void Run(const std::function<void(int member)>& work, int members);

 private:
  void HelperLoop(int member);

  std::mutex mu_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* work_ = nullptr;
  long generation_ = 0;
  int running_ = 0;
  int members_ = 1;  // of the current run
  bool stopping_ = false;
  std::vector<std::thread> helpers_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_THREAD_TEAM_H_
