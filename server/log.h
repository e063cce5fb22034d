#ifndef POSESTREAM_SERVER_LOG_H_
#define POSESTREAM_SERVER_LOG_H_

#include <string>

namespace posestream::server {

// One line on stderr: "2026-12-14T21:30:00.123Z posestream-server: <message>".
// (Debian 12's Abseil predates absl/log.)
void LogLine(const std::string& message);
// On by default; a fuzz target that makes millions of calls turns it off.
void EnableLogLines(bool enabled);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_LOG_H_
