#ifndef POSESTREAM_CORE_SUPPORT_TEXT_FILE_H_
#define POSESTREAM_CORE_SUPPORT_TEXT_FILE_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace posestream::core {

// Reads a whole file, refusing one larger than max_bytes (a hostile or wrong
// path must not make us allocate without bound).
absl::StatusOr<std::string> ReadTextFile(const std::string& path,
                                         std::size_t max_bytes);
// Writes a whole file atomically enough for our use: to path.tmp, then renamed.
absl::Status WriteTextFile(const std::string& path,
                           const std::string& contents);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SUPPORT_TEXT_FILE_H_
