#include "server/process_memory.h"

#include <malloc.h>

#include <atomic>
#include <chrono>

namespace posestream::server {
namespace {

using Clock = std::chrono::steady_clock;
// malloc_trim walks the whole heap (tens of ms with a big one), so it runs at
// most once per interval; a release asked for sooner waits for the reaper.
constexpr auto kMinTrimInterval = std::chrono::seconds(1);
std::atomic<int64_t> last_trim_ns{0};
std::atomic<bool> pending{false};

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             Clock::now().time_since_epoch())
      .count();
}

void Trim() {
  pending = false;
  last_trim_ns = NowNs();
  malloc_trim(0);
}

}  // namespace

void ReleaseFreedMemory() {
  const int64_t since = NowNs() - last_trim_ns.load();
  if (since >= std::chrono::nanoseconds(kMinTrimInterval).count()) {
    Trim();
  } else {
    pending = true;
  }
}

void ReleasePendingMemory() {
  if (pending.load()) Trim();
}

void LimitAllocatorArenas(int arenas) { mallopt(M_ARENA_MAX, arenas); }

}  // namespace posestream::server
