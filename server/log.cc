#include "server/log.h"

#include <atomic>
#include <cstdio>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace posestream::server {
namespace {
std::atomic<bool> log_lines{true};
}  // namespace

void EnableLogLines(bool enabled) { log_lines = enabled; }

void LogLine(const std::string& message) {
  if (!log_lines.load(std::memory_order_relaxed)) return;
  const std::string when = absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(),
                                            absl::UTCTimeZone());
  std::fprintf(stderr, "%s posestream-server: %s\n", when.c_str(),
               message.c_str());
}

}  // namespace posestream::server
