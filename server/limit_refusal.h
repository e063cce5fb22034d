#ifndef POSESTREAM_SERVER_LIMIT_REFUSAL_H_
#define POSESTREAM_SERVER_LIMIT_REFUSAL_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace posestream::server {

// A RESOURCE_EXHAUSTED that names the limit that refused the call (by its
// flag's name, e.g. "max_sessions_per_identity"), so that the service can
// count refusals by limit without parsing messages. The name travels as a
// status payload; the client sees only the message.
absl::Status LimitRefusal(absl::string_view limit, absl::string_view message);
// The limit named by LimitRefusal, or nothing for any other status.
std::optional<std::string> RefusingLimit(const absl::Status& status);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_LIMIT_REFUSAL_H_
