#ifndef POSESTREAM_SERVER_PARTICLE_BUDGET_H_
#define POSESTREAM_SERVER_PARTICLE_BUDGET_H_

#include <atomic>

#include "absl/status/status.h"

namespace posestream::server {

// A latency budget for one session's frames (--frame_budget_ms). When a
// frame's answer comes later than the budget after the frame arrived, the
// session's particle cap falls by shed_factor, or by the budget's share of the
// latency when that is smaller, down to min_particles; while answers come well
// within it (below recover_below of the budget), it climbs back by
// recover_factor towards the session's own count. Fewer particles cost
// accuracy but make every frame cheaper, so a server that falls behind trades
// a little accuracy for staying in real time instead of letting every
// session's latency grow. No frame is ever dropped.
//
// The climb is slow on purpose: every session of a loaded server climbs at
// once, and at 5 % a frame (session 8's) 12 sessions at 60 frames/s overshot
// together every second or two, each time holding up dozens of answers past
// 30 ms; at 1 % a frame, and only below 0.35 of the budget, they settle.
class ParticleBudget {
 public:
  struct Options {
    double frame_budget_ms = 0;  // 0: off
    int min_particles = 100;
    double shed_factor = 0.7;
    double recover_factor = 1.01;
    double recover_below = 0.35;
    bool enabled() const { return frame_budget_ms > 0; }
    absl::Status Validate() const;
  };

  // `max_particles`: the session's own count, the cap when nothing is shed.
  ParticleBudget(const Options& options, int max_particles);

  // After a frame answered `latency_ms` after it arrived (queueing included):
  // the cap for the session's next frame.
  int AfterFrame(double latency_ms);
  // Starts from `cap` instead of the session's own count (clamped to the
  // floor and the count): a session created while the others are shed starts
  // where they are, not at a full count that would hold them up further.
  void StartAt(int cap);
  // Read by other sessions' creations (StartAt's hint): atomic.
  int cap() const { return cap_.load(std::memory_order_relaxed); }
  int max_particles() const { return max_; }

 private:
  Options options_;
  int max_, floor_;
  std::atomic<int> cap_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_PARTICLE_BUDGET_H_
