#include "server/process_memory.h"

#include <malloc.h>

#include <atomic>
#include <chrono>

namespace posestream::server {
namespace {

using Clock = std::chrono::steady_clock;
// malloc_trim walks the whole heap (tens of ms with a big one) holding the
// allocator's locks, so every thread that allocates waits for it: a trim while
// 12 sessions streamed held up about 60 answers by 30-50 ms. So a trim waits
// until no frame has been tracked for this long, and at most one runs per
// interval; a release asked for sooner is left to the reaper.
constexpr auto kQuietBeforeTrim = std::chrono::seconds(1);
constexpr auto kMinTrimInterval = std::chrono::seconds(1);
std::atomic<int64_t> last_trim_ns{0};
std::atomic<int64_t> last_frame_ns{0};
std::atomic<bool> pending{false};

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             Clock::now().time_since_epoch())
      .count();
}

constexpr int64_t Ns(std::chrono::nanoseconds d) { return d.count(); }

bool Quiet(int64_t now) {
  return now - last_frame_ns.load() >= Ns(kQuietBeforeTrim);
}

void Trim(int64_t now) {
  pending = false;
  last_trim_ns = now;
  malloc_trim(0);
}

}  // namespace

void NoteFrameTracked() { last_frame_ns = NowNs(); }

void ReleaseFreedMemory() {
  const int64_t now = NowNs();
  if (Quiet(now) && now - last_trim_ns.load() >= Ns(kMinTrimInterval)) {
    Trim(now);
  } else {
    pending = true;
  }
}

void ReleasePendingMemory() {
  const int64_t now = NowNs();
  if (pending.load() && Quiet(now)) Trim(now);
}

void LimitAllocatorArenas(int arenas) { mallopt(M_ARENA_MAX, arenas); }

}  // namespace posestream::server
