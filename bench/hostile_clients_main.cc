// posestream_hostile_clients: the hostile half of bench/hostile_soak.sh.
//   posestream_hostile_clients --server HOST:PORT --dataset ROOT --model NAME
//       [--duration 10m] [--token_dir DIR] [--json FILE] [counts, sizes]
// Exits 0 when it ran for the duration (whatever the server refused), 1 when it
// could not start, 2 on a usage error.
#include <cstdio>
#include <fstream>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/time/time.h"
#include "bench/hostile_clients.h"
#include "client/replay_setup.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "the server");
ABSL_FLAG(std::string, dataset, "", "HumanEva-layout dataset root");
ABSL_FLAG(std::string, subject, "S1", "subject");
ABSL_FLAG(std::string, camera, "C1", "camera of the Walking_1 video sent");
ABSL_FLAG(std::string, model, "walking", "motion model name on the server");
ABSL_FLAG(int, particles, 500, "particles of the hostile sessions");
ABSL_FLAG(int, background_frames, 60, "background JPEGs per session");
ABSL_FLAG(absl::Duration, duration, absl::Minutes(10), "how long to run");
ABSL_FLAG(std::string, token_dir, "",
          "DIR/KIND.token (non_reader, canceller, flooder, churner), where it "
          "exists, is that behaviour's bearer token file");
ABSL_FLAG(int, non_readers, 2, "clients that never read their answers");
ABSL_FLAG(int, cancellers, 2, "clients that cancel their streams mid-frame");
ABSL_FLAG(int, flooders, 2, "clients that send maximum-size frames at full speed");
ABSL_FLAG(int, churners, 2, "clients that create and close sessions at full speed");
ABSL_FLAG(absl::Duration, non_reader_hold, absl::Seconds(20),
          "a non-reader cancels its stream after this and opens another");
ABSL_FLAG(absl::Duration, cancel_within, absl::Milliseconds(10),
          "cancellers cancel within this of writing");
ABSL_FLAG(int, max_frame_bytes, 4 << 20,
          "the flooders' frame size: the server's --max_frame_bytes");
ABSL_FLAG(int, churn_batch, 3, "sessions a churner opens before closing them");
ABSL_FLAG(uint64_t, seed, 1, "seed of the cancellers' timing");
ABSL_FLAG(std::string, json, "", "where to write the counts (also printed)");

namespace {

posestream::client::ClientSecurity TokenOf(const std::string& kind) {
  posestream::client::ClientSecurity s;
  const std::string dir = absl::GetFlag(FLAGS_token_dir);
  if (dir.empty()) return s;
  const std::string path = dir + "/" + kind + ".token";
  if (std::ifstream(path).good()) s.auth_token_file = path;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "hostile clients against posestream-server (bench/hostile_soak.sh)");
  absl::ParseCommandLine(argc, argv);
  namespace client = posestream::client;
  client::ReplaySource source;
  source.server = absl::GetFlag(FLAGS_server);
  source.dataset = absl::GetFlag(FLAGS_dataset);
  source.subject = absl::GetFlag(FLAGS_subject);
  source.camera = absl::GetFlag(FLAGS_camera);
  source.model = absl::GetFlag(FLAGS_model);
  source.background_frames = absl::GetFlag(FLAGS_background_frames);
  source.tracker.set_algorithm(posestream::v1::ICPF);
  source.tracker.set_num_particles(absl::GetFlag(FLAGS_particles));
  source.tracker.set_seed(1);
  if (source.dataset.empty()) {
    std::fprintf(stderr, "--dataset is required\n");
    return 2;
  }
  absl::StatusOr<client::PreparedReplay> prepared =
      client::PrepareReplay(source);
  if (!prepared.ok()) {
    std::fprintf(stderr, "%s\n", prepared.status().ToString().c_str());
    return 1;
  }
  posestream::bench::HostileClientsOptions o;
  o.server = source.server;
  o.request = std::move(prepared->request);
  o.frames = std::move(prepared->frames.jpeg);
  o.non_reader_security = TokenOf("non_reader");
  o.canceller_security = TokenOf("canceller");
  o.flooder_security = TokenOf("flooder");
  o.churner_security = TokenOf("churner");
  o.non_readers = absl::GetFlag(FLAGS_non_readers);
  o.cancellers = absl::GetFlag(FLAGS_cancellers);
  o.flooders = absl::GetFlag(FLAGS_flooders);
  o.churners = absl::GetFlag(FLAGS_churners);
  o.non_reader_hold = absl::GetFlag(FLAGS_non_reader_hold);
  o.cancel_within = absl::GetFlag(FLAGS_cancel_within);
  o.max_frame_bytes = absl::GetFlag(FLAGS_max_frame_bytes);
  o.churn_batch = absl::GetFlag(FLAGS_churn_batch);
  o.duration = absl::GetFlag(FLAGS_duration);
  o.seed = absl::GetFlag(FLAGS_seed);
  if (absl::Status s = o.Validate(); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 2;
  }
  absl::StatusOr<posestream::bench::HostileReport> report =
      posestream::bench::RunHostileClients(o);
  if (!report.ok()) {
    std::fprintf(stderr, "%s\n", report.status().ToString().c_str());
    return 1;
  }
  const std::string json = report->ToJson();
  std::fputs(json.c_str(), stdout);
  if (const std::string path = absl::GetFlag(FLAGS_json); !path.empty()) {
    std::ofstream(path) << json;
  }
  return 0;
}
