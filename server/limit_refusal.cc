#include "server/limit_refusal.h"

#include "absl/strings/cord.h"

namespace posestream::server {
namespace {
constexpr absl::string_view kLimitPayload = "posestream.limit";
}  // namespace

absl::Status LimitRefusal(absl::string_view limit, absl::string_view message) {
  absl::Status s = absl::ResourceExhaustedError(message);
  s.SetPayload(kLimitPayload, absl::Cord(limit));
  return s;
}

std::optional<std::string> RefusingLimit(const absl::Status& status) {
  if (status.code() != absl::StatusCode::kResourceExhausted)
    return std::nullopt;
  const auto limit = status.GetPayload(kLimitPayload);  // absl::optional
  if (!limit) return std::nullopt;
  return std::string(*limit);
}

}  // namespace posestream::server
