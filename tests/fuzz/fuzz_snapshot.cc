// Session snapshot files as a restarting server reads them.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "server/session_snapshot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<posestream::snapshot::v1::SessionSnapshot> s =
      posestream::server::DecodeSnapshotFile(bytes);
  if (s.ok()) (void)posestream::server::SessionStateOf(*s);
  return 0;
}
