#include "server/directory_snapshot_store.h"

#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/support/text_file.h"

namespace posestream::server {

namespace fs = std::filesystem;

absl::StatusOr<std::unique_ptr<DirectorySnapshotStore>>
DirectorySnapshotStore::Create(const Options& options) {
  if (options.dir.empty())
    return absl::InvalidArgumentError("snapshot directory is empty");
  std::error_code ec;
  fs::create_directories(options.dir, ec);
  if (ec)
    return absl::UnavailableError(
        absl::StrCat("snapshot directory ", options.dir, ": ", ec.message()));
  return std::unique_ptr<DirectorySnapshotStore>(
      new DirectorySnapshotStore(options));
}

std::string DirectorySnapshotStore::Describe() const {
  return absl::StrCat("directory ", options_.dir);
}

std::string DirectorySnapshotStore::PathOf(const std::string& id) const {
  return (fs::path(options_.dir) / (id + ".snapshot")).string();
}

absl::Status DirectorySnapshotStore::Put(const std::string& id,
                                         std::string_view bytes) {
  return core::WriteTextFile(PathOf(id), std::string(bytes));
}

absl::StatusOr<std::string> DirectorySnapshotStore::Get(const std::string& id) {
  absl::StatusOr<std::string> bytes =
      core::ReadTextFile(PathOf(id), options_.max_bytes);
  // ReadTextFile calls a file over the limit an invalid argument.
  if (bytes.status().code() == absl::StatusCode::kInvalidArgument)
    return absl::ResourceExhaustedError(bytes.status().message());
  return bytes;
}

absl::Status DirectorySnapshotStore::Remove(const std::string& id) {
  std::error_code ec;
  fs::remove(PathOf(id), ec);  // false without an error when there is none
  if (ec)
    return absl::UnavailableError(
        absl::StrCat(PathOf(id), ": cannot remove: ", ec.message()));
  return absl::OkStatus();
}

absl::Status DirectorySnapshotStore::SetAside(const std::string& id) {
  std::error_code ec;
  fs::rename(PathOf(id), PathOf(id) + ".refused", ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    return absl::UnavailableError(
        absl::StrCat(PathOf(id), ": cannot rename: ", ec.message()));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::string>> DirectorySnapshotStore::List() {
  std::error_code ec;
  std::vector<std::string> ids;
  for (const auto& e : fs::directory_iterator(options_.dir, ec)) {
    if (e.path().extension() == ".snapshot")
      ids.push_back(e.path().stem().string());
  }
  if (ec)
    return absl::UnavailableError(
        absl::StrCat("snapshot directory ", options_.dir, ": ", ec.message()));
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace posestream::server
