#ifndef POSESTREAM_BENCH_HOSTILE_CLIENTS_H_
#define POSESTREAM_BENCH_HOSTILE_CLIENTS_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "posestream/v1/tracker.pb.h"

namespace posestream::bench {

// Clients that misbehave against a posestream-server at once, for the soak of
// issue 21 (bench/hostile_soak.sh): they hold streams without reading, cancel
// in the middle of frames, flood maximum-size frames and churn sessions. They
// never check answers: what they measure is what the server refused and how
// (a well-behaved load beside them measures the harm).
struct HostileClientsOptions {
  std::string server = "127.0.0.1:50051";
  // Per behaviour, how it reaches the server: an identity's token file makes
  // that identity's limits bite (the anonymous identity has none).
  client::ClientSecurity non_reader_security, canceller_security,
      flooder_security, churner_security;
  // A valid session request of the frames' camera; each client gets its own
  // session id, prefixed with `id_prefix`.
  v1::CreateSessionRequest request;
  std::vector<std::string> frames;  // JPEGs of the request's camera, not empty
  std::string id_prefix = "hostile";
  // Clients of each behaviour (threads, each with a session of its own; the
  // churners with as many as they get).
  int non_readers = 2, cancellers = 2, flooders = 2, churners = 2;
  // Non-readers write frames and never read; after this a stream is cancelled
  // and a new one opened (a client that comes back and does it again).
  absl::Duration non_reader_hold = absl::Seconds(20);
  // Cancellers cancel each stream within this of writing its frame, so that
  // some cancels land while the frame is queued or being tracked.
  absl::Duration cancel_within = absl::Milliseconds(10);
  // Flooders' frame size: a real frame padded to the server's --max_frame_bytes
  // (decoded and tracked when admitted); every 16th is one byte over (refused).
  int max_frame_bytes = 4 << 20;
  // Churners create this many sessions, then close them all, as fast as the
  // server lets them.
  int churn_batch = 3;
  absl::Duration duration = absl::Minutes(10);
  uint64_t seed = 1;

  absl::Status Validate() const;
};

// Counts by behaviour and event, e.g. {"flooder", "answer INVALID_ARGUMENT"}.
struct HostileReport {
  std::map<std::string, std::map<std::string, int64_t>> counts;
  std::string ToJson() const;
};

// Runs every behaviour for `duration`; fails only when nothing can start (bad
// options, no connection).
absl::StatusOr<HostileReport> RunHostileClients(
    const HostileClientsOptions& options);

}  // namespace posestream::bench

#endif  // POSESTREAM_BENCH_HOSTILE_CLIENTS_H_
