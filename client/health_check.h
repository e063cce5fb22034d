#ifndef POSESTREAM_CLIENT_HEALTH_CHECK_H_
#define POSESTREAM_CLIENT_HEALTH_CHECK_H_

#include <chrono>
#include <string>

#include "absl/status/statusor.h"
#include "client/connection.h"

namespace posestream::client {

// grpc.health.v1.Health/Check for the whole server (service ""): true when
// SERVING. Used by `posestream health` (the container's HEALTHCHECK).
absl::StatusOr<bool> CheckServing(const std::string& server,
                                  const ClientSecurity& security,
                                  std::chrono::milliseconds timeout);

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_HEALTH_CHECK_H_
