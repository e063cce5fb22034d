#ifndef POSESTREAM_SERVER_SNAPSHOT_STORE_H_
#define POSESTREAM_SERVER_SNAPSHOT_STORE_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace posestream::server {

// Where session snapshots (session_snapshot.h's encoded bytes) wait for the
// next server: one value per session id, always written whole. A fleet shares
// one store, so that any replica can resume any session.
//
// Failures are values: UNAVAILABLE when the store cannot be reached (the
// caller goes on without it), NOT_FOUND from Get when the session has no
// snapshot, RESOURCE_EXHAUSTED when a stored value exceeds the reader's limit.
// Every method may be called from any thread.
class SnapshotStore {
 public:
  virtual ~SnapshotStore() = default;

  // For logs: "directory /snapshots", "redis://host:6379/0".
  virtual std::string Describe() const = 0;
  // Replaces session `id`'s snapshot.
  virtual absl::Status Put(const std::string& id, std::string_view bytes) = 0;
  virtual absl::StatusOr<std::string> Get(const std::string& id) = 0;
  // OK when there was nothing to remove.
  virtual absl::Status Remove(const std::string& id) = 0;
  // Moves a snapshot that was refused out of the way of later restores, and
  // keeps it for inspection.
  virtual absl::Status SetAside(const std::string& id) = 0;
  // The ids of every snapshot held (those set aside excluded), for a server
  // that restores all of them at start.
  virtual absl::StatusOr<std::vector<std::string>> List() = 0;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SNAPSHOT_STORE_H_
