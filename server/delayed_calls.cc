#include "server/delayed_calls.h"

namespace posestream::server {

DelayedCalls::DelayedCalls() : thread_([this] { Loop(); }) {}

DelayedCalls::~DelayedCalls() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    flushing_ = stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void DelayedCalls::At(Clock::time_point due, std::function<void()> call) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    calls_.emplace(flushing_ ? Clock::time_point::min() : due,
                   std::move(call));
  }
  cv_.notify_all();
}

void DelayedCalls::Flush() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    flushing_ = true;
  }
  cv_.notify_all();
}

bool DelayedCalls::idle() const {
  std::lock_guard<std::mutex> lock(mu_);
  return calls_.empty() && running_ == 0;
}

int DelayedCalls::waiting() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(calls_.size());
}

void DelayedCalls::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    if (calls_.empty()) {
      if (stopping_) return;
      cv_.wait(lock);
      continue;
    }
    const auto first = calls_.begin();
    if (!flushing_ && first->first > Clock::now()) {
      cv_.wait_until(lock, first->first);
      continue;
    }
    std::function<void()> call = std::move(first->second);
    calls_.erase(first);
    ++running_;
    // Outside the lock: a callback may schedule another.
    lock.unlock();
    call();
    lock.lock();
    --running_;
  }
}

}  // namespace posestream::server
