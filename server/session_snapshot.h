#ifndef POSESTREAM_SERVER_SESSION_SNAPSHOT_H_
#define POSESTREAM_SERVER_SESSION_SNAPSHOT_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/tracking_session.h"
#include "posestream/snapshot/v1/session_snapshot.pb.h"

namespace posestream::server {

// A snapshot file: one header line
//   posestream-snapshot VERSION CRC32 LENGTH
// (CRC32 of the payload, 8 hex digits; LENGTH in bytes) and then the payload,
// a snapshot::v1::SessionSnapshot. A file of another version, of the wrong
// length or checksum, or whose payload does not parse is refused.
inline constexpr int kSnapshotVersion = 1;

std::string EncodeSnapshotFile(const snapshot::v1::SessionSnapshot& snapshot);
// The same file, with the session's request given apart (`snapshot`'s own
// create_request must be empty): the request is most of the bytes, and is
// copied once, into the file, instead of into the message first.
std::string EncodeSnapshotFile(const snapshot::v1::SessionSnapshot& snapshot,
                               absl::string_view create_request);
absl::StatusOr<snapshot::v1::SessionSnapshot> DecodeSnapshotFile(
    std::string_view bytes);

// The tracker's part of a snapshot, and back (the latter checks sizes).
void FillSnapshotState(const core::SessionState& state,
                       snapshot::v1::SessionSnapshot* out);
absl::StatusOr<core::SessionState> SessionStateOf(
    const snapshot::v1::SessionSnapshot& snapshot);

// CRC-32 (zlib's) of bytes; also fingerprints motion models, so that a
// snapshot is never continued with a different model of the same name.
uint32_t Crc32(std::string_view bytes);
uint32_t ModelFingerprint(const core::MotionModel& model);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SESSION_SNAPSHOT_H_
