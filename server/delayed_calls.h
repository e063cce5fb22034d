#ifndef POSESTREAM_SERVER_DELAYED_CALLS_H_
#define POSESTREAM_SERVER_DELAYED_CALLS_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

namespace posestream::server {

// Runs callbacks at later times, on one thread of its own. The service uses it
// to slow down an identity over its quota: a refused CreateSession is
// answered only after a pause, and a stream whose frame was refused reads its
// next frame only after one. A client that retries at once, ignoring
// RESOURCE_EXHAUSTED, then costs the server one request per pause instead of
// as many as it can send, and the transport's flow control holds back the
// rest (on loopback two such churners sent about 420 MB/s of refused
// requests). Nothing is dropped: every callback runs, at its time or, once
// Flush was called, at once.
class DelayedCalls {
 public:
  using Clock = std::chrono::steady_clock;

  DelayedCalls();
  ~DelayedCalls();  // runs what waits (as Flush), then joins
  DelayedCalls(const DelayedCalls&) = delete;
  DelayedCalls& operator=(const DelayedCalls&) = delete;

  // Runs `call` at `due` (the same due time keeps the order of the calls).
  void At(Clock::time_point due, std::function<void()> call);
  // Runs every waiting callback now, and every later one at once: for a
  // server that drains.
  void Flush();
  int waiting() const;
  // No callback waits or runs: what a drain waits for before the transport
  // stops, or a flushed refusal's answer could be cut off.
  bool idle() const;

 private:
  void Loop();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::multimap<Clock::time_point, std::function<void()>> calls_;
  bool flushing_ = false, stopping_ = false;
  int running_ = 0;  // callbacks taken off calls_ and not yet returned
  std::thread thread_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_DELAYED_CALLS_H_
