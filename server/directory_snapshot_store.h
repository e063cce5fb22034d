#ifndef POSESTREAM_SERVER_DIRECTORY_SNAPSHOT_STORE_H_
#define POSESTREAM_SERVER_DIRECTORY_SNAPSHOT_STORE_H_

#include <cstddef>
#include <memory>
#include <string>

#include "server/snapshot_store.h"

namespace posestream::server {

// Snapshots as files `DIR/ID.snapshot` (written to a temporary name, then
// renamed, so that a reader never sees half a file); one set aside is renamed
// `ID.snapshot.refused`. A fleet shares the directory over a network file
// system (a ReadWriteMany volume).
class DirectorySnapshotStore final : public SnapshotStore {
 public:
  struct Options {
    std::string dir;
    // Largest file Get reads back (bytes).
    std::size_t max_bytes = 256u << 20;
  };
  // Creates the directory when it is missing.
  static absl::StatusOr<std::unique_ptr<DirectorySnapshotStore>> Create(
      const Options& options);

  std::string Describe() const override;
  absl::Status Put(const std::string& id, std::string_view bytes) override;
  absl::StatusOr<std::string> Get(const std::string& id) override;
  absl::Status Remove(const std::string& id) override;
  absl::Status SetAside(const std::string& id) override;
  absl::StatusOr<std::vector<std::string>> List() override;

 private:
  explicit DirectorySnapshotStore(const Options& options)
      : options_(options) {}
  std::string PathOf(const std::string& id) const;
  Options options_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_DIRECTORY_SNAPSHOT_STORE_H_
