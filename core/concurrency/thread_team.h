#ifndef POSESTREAM_CORE_CONCURRENCY_THREAD_TEAM_H_
#define POSESTREAM_CORE_CONCURRENCY_THREAD_TEAM_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace posestream::core {

// A fixed team of threads that shares out the indices of a loop: member 0 is
// the caller, so a team of 1 starts no thread. Made once per filter, so that a
// step does not pay for starting threads.
//
// Indices are handed out in small chunks to whichever member asks first, and
// a helper that wakes after every index is taken joins no more: when the other
// core is busy (another session, the look-ahead's decode), the caller does the
// work itself instead of waiting for a helper to be scheduled.
class ThreadTeam {
 public:
  explicit ThreadTeam(int size);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }
  // Calls body(member, index) once for every index in [0, count), on at most
  // `members` members (clamped to 1..size()) at once; returns when all calls
  // have returned. Which member runs an index varies from run to run, so the
  // body must not depend on it beyond using per-member scratch. Not
  // reentrant.
  void ForEach(int count, int members,
               const std::function<void(int member, int index)>& body);

 private:
  void HelperLoop(int member);
  // Runs chunks of the current loop until none is left.
  void Work(int member);

  std::mutex mu_;
  std::condition_variable start_, done_;
  const std::function<void(int, int)>* body_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};  // the first index not yet handed out
  long generation_ = 0;
  bool finished_ = true;  // the current loop's indices are all done
  int active_ = 0;        // helpers inside the current loop
  int members_ = 1;       // of the current loop
  bool stopping_ = false;
  std::vector<std::thread> helpers_;
};

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_CONCURRENCY_THREAD_TEAM_H_
