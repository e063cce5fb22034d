// posestream-server: the tracking service (DESIGN §6).
#include <csignal>
#include <cstdio>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "core/concurrency/library_threads.h"
#include "server/log.h"
#include "server/process_memory.h"
#include "server/tracker_server.h"

ABSL_FLAG(std::string, address, "0.0.0.0:50051",
          "host:port to listen on (port 0 picks a free one)");
ABSL_FLAG(std::string, model_dir, "models",
          "directory of *.model files; a model's name is its file name");
ABSL_FLAG(int, max_sessions, 16,
          "sessions held at once; more get RESOURCE_EXHAUSTED");
ABSL_FLAG(int, max_sessions_per_identity, 8,
          "sessions one identity (--auth_token_file) may hold; more get "
          "RESOURCE_EXHAUSTED");
ABSL_FLAG(double, max_frames_per_second_per_identity, 240,
          "frames per second one identity (--auth_token_file) may send over "
          "all its streams, with a burst of one second's worth; frames over "
          "it are refused with RESOURCE_EXHAUSTED (0: no quota)");
ABSL_FLAG(double, max_creates_per_second_per_identity, 2,
          "CreateSession calls per second one identity (--auth_token_file) "
          "may make, with a burst of --create_burst_per_identity; calls over "
          "it are refused with RESOURCE_EXHAUSTED (0: no quota)");
ABSL_FLAG(double, create_burst_per_identity, 8,
          "CreateSession calls one identity may make at once (0: one "
          "second's worth of --max_creates_per_second_per_identity)");
ABSL_FLAG(int, quota_pause_ms, 100,
          "an identity over a quota is slowed down: a refused CreateSession "
          "is answered this long after it came, and a stream whose frame was "
          "refused reads its next frame after a pause that starts at one "
          "frame interval and doubles with each refusal in a row, up to this "
          "(ms, 0..60000; 0: at once)");
ABSL_FLAG(int, max_smoothing_lag, 10,
          "largest TrackerConfig.smoothing_lag a session may ask for (frames; "
          "0: no smoothing; also under --answers_kept; refused with "
          "--snapshot_every_frames)");
ABSL_FLAG(int, max_prediction_steps, 30,
          "a frame whose index jumps further ahead of the session's last is "
          "predicted this many motion steps (1..100000): bounds one frame's "
          "cost, which grows with the steps");
ABSL_FLAG(int, answers_kept, 16,
          "answers kept per session for frames a client sends again after "
          "losing their answers");
ABSL_FLAG(absl::Duration, session_ttl, absl::Seconds(300),
          "an idle session is dropped after this");
ABSL_FLAG(int, max_message_bytes, 8 << 20, "largest gRPC message accepted");
ABSL_FLAG(int, http2_stream_window_kb, 1024,
          "each stream's HTTP/2 receive window (KiB, 64..65536): what a "
          "client may send ahead of what the server has read; 0: gRPC's BDP "
          "probing grows it without a bound");
ABSL_FLAG(int, max_frame_bytes, 4 << 20, "largest JPEG accepted");
ABSL_FLAG(
    int, max_jpeg_width, 4096,
    "largest JPEG width accepted, read from the header before decoding (px)");
ABSL_FLAG(
    int, max_jpeg_height, 4096,
    "largest JPEG height accepted, read from the header before decoding (px)");
ABSL_FLAG(int, max_background_frames, 120,
          "most background JPEGs in CreateSession");
ABSL_FLAG(int, max_particles, 5000, "most particles a session may ask for");
ABSL_FLAG(double, frame_budget_ms, 0,
          "latency budget (ms, arrival to answer): a session whose answers "
          "come later sheds particles, down to --budget_min_particles, and "
          "takes them back when it is in time again (0: off)");
ABSL_FLAG(int, budget_min_particles, 100,
          "the fewest particles the frame budget leaves a session");
ABSL_FLAG(int, workers, 0, "frame-processing threads (0: one per core)");
ABSL_FLAG(int, create_nice, -1,
          "nice value (0..19) of the thread that creates sessions; above 0 a "
          "creation yields the cores to running sessions' frames (-1: 19 "
          "with --frame_budget_ms, else 0)");
ABSL_FLAG(int, over_share_nice, 19,
          "nice value (1..19) of the threads that track the frames of an "
          "identity using more than its part of the workers, so that the "
          "identities within their part are served first (0: no such "
          "threads; the workers alone share out by use)");
ABSL_FLAG(int, max_pending_creates, 8,
          "CreateSession calls waiting or running at once; more are refused "
          "with RESOURCE_EXHAUSTED");
ABSL_FLAG(std::string, snapshot_dir, "",
          "directory for session snapshots: written on SIGTERM (drain), "
          "restored at start");
ABSL_FLAG(std::string, snapshot_store, "",
          "redis://HOST[:PORT][/DB]: keep session snapshots in Redis instead "
          "of --snapshot_dir (one key per session, expiring after "
          "--session_ttl)");
ABSL_FLAG(std::string, snapshot_key_prefix, "posestream:snapshot:",
          "with --snapshot_store: a session's key is this prefix + its id");
ABSL_FLAG(absl::Duration, snapshot_store_timeout, absl::Seconds(2),
          "with --snapshot_store: the time to connect and for each command");
ABSL_FLAG(int, snapshot_max_pending, 1024,
          "sessions whose snapshot may wait for the store at once; more are "
          "dropped and counted");
ABSL_FLAG(
    bool, snapshot_shared, false,
    "the snapshot directory or store is shared by a fleet: restore a session "
    "when a call first names it, never all at start");
ABSL_FLAG(int, snapshot_every_frames, 0,
          "also snapshot a session every N tracked frames (0: only on drain)");
ABSL_FLAG(std::string, tls_cert, "",
          "PEM certificate chain; with --tls_key the server speaks TLS only");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls_cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA bundle; clients must present a certificate it signed");
ABSL_FLAG(std::string, auth_token_file, "",
          "file of 'IDENTITY TOKEN' lines; every call then needs metadata "
          "'authorization: Bearer TOKEN' and sessions belong to identities");
ABSL_FLAG(int, session_threads, 0,
          "threads one session may use while the others leave workers idle "
          "(0: as many as --workers)");
ABSL_FLAG(absl::Duration, shutdown_grace, absl::Seconds(10),
          "on SIGTERM/SIGINT, time left to open streams");
ABSL_FLAG(int, metrics_port, 0,
          "Prometheus text metrics on http://0.0.0.0:PORT/metrics (0: off)");
ABSL_FLAG(absl::Duration, min_ping_interval, absl::Seconds(10),
          "keepalive pings faster than this are refused");

namespace {
volatile std::sig_atomic_t g_signal = 0;
void OnSignal(int sig) { g_signal = sig; }
}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "posestream-server --model_dir DIR [--address HOST:PORT] [flags]");
  posestream::core::RunLibrariesOnCallerThreads();
  posestream::server::LimitAllocatorArenas(2);
  absl::ParseCommandLine(argc, argv);
  namespace ps = posestream::server;
  absl::StatusOr<std::map<std::string, posestream::core::MotionModel>> models =
      ps::LoadModelDirectory(absl::GetFlag(FLAGS_model_dir));
  if (!models.ok()) {
    std::fprintf(stderr, "posestream-server: %s\n",
                 std::string(models.status().message()).c_str());
    return 1;
  }
  ps::TrackerServer::Options o;
  o.address = absl::GetFlag(FLAGS_address);
  o.sessions.max_sessions = absl::GetFlag(FLAGS_max_sessions);
  o.sessions.max_sessions_per_identity =
      absl::GetFlag(FLAGS_max_sessions_per_identity);
  o.sessions.answers_kept = absl::GetFlag(FLAGS_answers_kept);
  o.sessions.max_smoothing_lag = absl::GetFlag(FLAGS_max_smoothing_lag);
  o.sessions.max_prediction_steps = absl::GetFlag(FLAGS_max_prediction_steps);
  o.frame_quota.per_second =
      absl::GetFlag(FLAGS_max_frames_per_second_per_identity);
  o.create_quota.per_second =
      absl::GetFlag(FLAGS_max_creates_per_second_per_identity);
  o.create_quota.burst = absl::GetFlag(FLAGS_create_burst_per_identity);
  o.quota_pause = std::chrono::milliseconds(absl::GetFlag(FLAGS_quota_pause_ms));
  o.sessions.session_ttl =
      absl::ToChronoMilliseconds(absl::GetFlag(FLAGS_session_ttl));
  o.sessions.max_background_frames = absl::GetFlag(FLAGS_max_background_frames);
  o.sessions.max_particles = absl::GetFlag(FLAGS_max_particles);
  o.sessions.session_threads = absl::GetFlag(FLAGS_session_threads);
  o.sessions.budget.frame_budget_ms = absl::GetFlag(FLAGS_frame_budget_ms);
  o.sessions.budget.min_particles = absl::GetFlag(FLAGS_budget_min_particles);
  o.sessions.snapshot_dir = absl::GetFlag(FLAGS_snapshot_dir);
  o.sessions.snapshot_store = absl::GetFlag(FLAGS_snapshot_store);
  o.sessions.snapshot_key_prefix = absl::GetFlag(FLAGS_snapshot_key_prefix);
  o.sessions.snapshot_store_timeout =
      absl::ToChronoMilliseconds(absl::GetFlag(FLAGS_snapshot_store_timeout));
  o.sessions.max_pending_snapshots = absl::GetFlag(FLAGS_snapshot_max_pending);
  o.sessions.snapshot_every_frames = absl::GetFlag(FLAGS_snapshot_every_frames);
  o.sessions.restore_on_start = !absl::GetFlag(FLAGS_snapshot_shared);
  o.sessions.jpeg.max_bytes =
      static_cast<std::size_t>(absl::GetFlag(FLAGS_max_frame_bytes));
  o.sessions.jpeg.max_width = absl::GetFlag(FLAGS_max_jpeg_width);
  o.sessions.jpeg.max_height = absl::GetFlag(FLAGS_max_jpeg_height);
  o.max_message_bytes = absl::GetFlag(FLAGS_max_message_bytes);
  o.http2_stream_window_kb = absl::GetFlag(FLAGS_http2_stream_window_kb);
  o.workers = absl::GetFlag(FLAGS_workers);
  o.create_nice = absl::GetFlag(FLAGS_create_nice);
  o.over_share_nice = absl::GetFlag(FLAGS_over_share_nice);
  o.max_pending_creates = absl::GetFlag(FLAGS_max_pending_creates);
  o.tls_cert_file = absl::GetFlag(FLAGS_tls_cert);
  o.tls_key_file = absl::GetFlag(FLAGS_tls_key);
  o.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca);
  o.auth_token_file = absl::GetFlag(FLAGS_auth_token_file);
  if (absl::GetFlag(FLAGS_metrics_port) > 0)
    o.metrics_address =
        absl::StrCat("0.0.0.0:", absl::GetFlag(FLAGS_metrics_port));
  o.min_ping_interval =
      absl::ToChronoMilliseconds(absl::GetFlag(FLAGS_min_ping_interval));
  const std::size_t model_count = models->size();
  absl::StatusOr<std::unique_ptr<ps::TrackerServer>> server =
      ps::TrackerServer::Start(o, std::move(*models));
  if (!server.ok()) {
    std::fprintf(stderr, "posestream-server: %s\n",
                 std::string(server.status().message()).c_str());
    return 1;
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  ps::LogLine(absl::StrCat("listening on port ", (*server)->port(), " with ",
                           model_count, " motion model(s)"));
  while (g_signal == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ps::LogLine(absl::StrCat(
      "signal ", static_cast<int>(g_signal), ", draining (grace ",
      absl::FormatDuration(absl::GetFlag(FLAGS_shutdown_grace)), ")"));
  (*server)->BeginDrain();
  (*server)->Shutdown(
      absl::ToChronoMilliseconds(absl::GetFlag(FLAGS_shutdown_grace)));
  (*server).reset();  // finishes queued frames and frees every session
  ps::LogLine("stopped");
  return 0;
}
