#include "server/log.h"

#include <cstdio>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace posestream::server {

void LogLine(const std::string& message) {
  const std::string when = absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(),
                                            absl::UTCTimeZone());
  std::fprintf(stderr, "%s posestream-server: %s\n", when.c_str(),
               message.c_str());
}

}  // namespace posestream::server
