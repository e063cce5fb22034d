#ifndef POSESTREAM_CLIENT_LOAD_COMMAND_H_
#define POSESTREAM_CLIENT_LOAD_COMMAND_H_

#include <string>

#include "absl/status/status.h"
#include "client/replay_command.h"

namespace posestream::client {

// `posestream load`: N concurrent sessions replaying the same video. The frames
// are read once, up front, so that the generator spends little CPU.
struct LoadOptions {
  ReplaySource source;
  int sessions = 4;
  int frames = 300;  // per session; more than the video repeats it
  std::string json;  // the summary file
  // Optional: one row per answer (session, frame, sent at s from the start,
  // latency ms), to see when the slow answers came.
  std::string latency_csv;
};

absl::Status RunLoad(const LoadOptions& options);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_LOAD_COMMAND_H_
