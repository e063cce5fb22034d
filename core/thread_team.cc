#include "core/thread_team.h"

#include <algorithm>

namespace posestream::core {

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

void ThreadTeam::Run(const std::function<void(int)>& work, int members) {
  members = std::clamp(members, 1, size());
  if (members == 1) {
    work(0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    work_ = &work;
    members_ = members;
    running_ = members - 1;
    ++generation_;
  }
  start_.notify_all();
  work(0);
  std::unique_lock<std::mutex> lock(mu_);
  done_.wait(lock, [this] { return running_ == 0; });
  work_ = nullptr;
}

void ThreadTeam::HelperLoop(int member) {
  long seen = 0;
  for (;;) {
    const std::function<void(int)>* work;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      if (member >= members_) continue;  // not needed in this run
      work = work_;
    }
    (*work)(member);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--running_ == 0) done_.notify_one();
    }
  }
}

}  // namespace posestream::core
