#ifndef POSESTREAM_SERVER_STATUS_MAPPING_H_
#define POSESTREAM_SERVER_STATUS_MAPPING_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace posestream::server {

// The one place where absl::Status becomes grpc::Status. Client-facing codes
// keep their message; INTERNAL, UNKNOWN and DATA_LOSS become a generic message
// so that no internal detail (paths, library errors) leaks to clients.
grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_STATUS_MAPPING_H_
