#include "server/server_metrics.h"

#include <microhttpd.h>
#include <netdb.h>
#include <netinet/in.h>
#include <prometheus/text_serializer.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "server/log.h"

namespace posestream::server {
namespace {

// The HTTP thread's stack, given explicitly so that it does not depend on the
// RLIMIT_STACK the process happens to start with. Static TLS comes out of it
// (68 KiB in the container image); a scrape itself needs a few KiB. Untouched
// pages cost no memory.
constexpr size_t kHttpThreadStackBytes = 8 << 20;
// A scrape is one short request; these bound what idle or hostile clients of
// the metrics port can hold.
constexpr unsigned kMaxHttpConnections = 16;
constexpr unsigned kHttpConnectionTimeoutSeconds = 10;

void LogHttpError(void* /*cls*/, const char* format, va_list args) {
  char line[512];
  std::vsnprintf(line, sizeof(line), format, args);
  absl::string_view message(line);
  while (!message.empty() && message.back() == '\n') message.remove_suffix(1);
  LogLine(absl::StrCat("metrics endpoint: ", message));
}

// Queues a `status` answer with `body` (copied) on `connection`.
MHD_Result Reply(MHD_Connection* connection, unsigned status,
                 const std::string& body, const char* content_type) {
  MHD_Response* response = MHD_create_response_from_buffer(
      body.size(), const_cast<char*>(body.data()), MHD_RESPMEM_MUST_COPY);
  if (response == nullptr) return MHD_NO;
  MHD_add_response_header(response, MHD_HTTP_HEADER_CONTENT_TYPE, content_type);
  if (status == MHD_HTTP_METHOD_NOT_ALLOWED)
    MHD_add_response_header(response, MHD_HTTP_HEADER_ALLOW, "GET, HEAD");
  const MHD_Result queued = MHD_queue_response(connection, status, response);
  MHD_destroy_response(response);
  return queued;
}

// libmicrohttpd's request handler; `cls` is the ServerMetrics.
MHD_Result AnswerHttp(void* cls, MHD_Connection* connection, const char* url,
                      const char* method, const char* /*version*/,
                      const char* /*upload_data*/, size_t* /*upload_data_size*/,
                      void** /*state*/) {
  const absl::string_view m(method);
  if (m != MHD_HTTP_METHOD_GET && m != MHD_HTTP_METHOD_HEAD)
    return Reply(connection, MHD_HTTP_METHOD_NOT_ALLOWED, "", "text/plain");
  if (absl::string_view(url) != "/metrics")
    return Reply(connection, MHD_HTTP_NOT_FOUND, "not found: try /metrics\n",
                 "text/plain");
  return Reply(connection, MHD_HTTP_OK,
               static_cast<const ServerMetrics*>(cls)->Text(),
               "text/plain; version=0.0.4; charset=utf-8");
}

// Resident set size of this process (bytes) from /proc/self/statm, or -1.
double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  long size_pages = 0, resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return -1;
  return static_cast<double>(resident_pages) * sysconf(_SC_PAGESIZE);
}

const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  // 0.1 ms .. 1 s: a 60 Hz frame has 16.7 ms.
  static const prometheus::Histogram::BucketBoundaries b = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.0075, 0.01, 0.0125,
      0.015,  0.02,    0.025,  0.05,  0.1,    0.25,  0.5,    1.0};
  return b;
}

const prometheus::Histogram::BucketBoundaries& SnapshotBuckets() {
  // 10 us (a frame's hand-over) .. 2.5 s (a few MB to a slow store).
  static const prometheus::Histogram::BucketBoundaries b = {
      0.00001, 0.000025, 0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
      0.01,    0.025,    0.05,    0.1,    0.25,    0.5,    1.0,   2.5};
  return b;
}

}  // namespace

ServerMetrics::ServerMetrics()
    : registry_(std::make_shared<prometheus::Registry>()) {
  frames_ = &prometheus::BuildCounter()
                 .Name("posestream_frames_total")
                 .Help("Frames tracked")
                 .Register(*registry_)
                 .Add({});
  errors_ = &prometheus::BuildCounter()
                 .Name("posestream_frame_errors_total")
                 .Help("Frames refused, by reason (gRPC status code)")
                 .Register(*registry_);
  unauthenticated_ = &prometheus::BuildCounter()
                          .Name("posestream_unauthenticated_calls_total")
                          .Help("Calls refused for a missing or unknown token")
                          .Register(*registry_)
                          .Add({});
  limit_refusals_ = &prometheus::BuildCounter()
                         .Name("posestream_limit_refusals_total")
                         .Help(
                             "Calls and frames refused by a limit, by the "
                             "limit's flag")
                         .Register(*registry_);
  superseded_ = &prometheus::BuildCounter()
                     .Name("posestream_streams_superseded_total")
                     .Help(
                         "Track streams taken over by a newer stream of "
                         "their session")
                     .Register(*registry_)
                     .Add({});
  sessions_ = &prometheus::BuildGauge()
                   .Name("posestream_active_sessions")
                   .Help("Sessions held")
                   .Register(*registry_)
                   .Add({});
  streams_ = &prometheus::BuildGauge()
                  .Name("posestream_open_streams")
                  .Help("Track streams open")
                  .Register(*registry_)
                  .Add({});
  evaluated_ = &prometheus::BuildCounter()
                    .Name("posestream_particles_evaluated_total")
                    .Help("Bottom-layer likelihood evaluations")
                    .Register(*registry_)
                    .Add({});
  pruned_ = &prometheus::BuildCounter()
                 .Name("posestream_particles_pruned_total")
                 .Help("Particles rejected by the image criteria")
                 .Register(*registry_)
                 .Add({});
  reseeded_ = &prometheus::BuildCounter()
                   .Name("posestream_particles_reseeded_total")
                   .Help(
                       "Particles replaced by silhouette hypotheses while "
                       "a track was lost")
                   .Register(*registry_)
                   .Add({});
  frames_shed_ = &prometheus::BuildCounter()
                      .Name("posestream_frames_shed_total")
                      .Help(
                          "Frames tracked with fewer particles than their "
                          "session's count because the server was behind "
                          "its frame budget")
                      .Register(*registry_)
                      .Add({});
  frames_over_share_ =
      &prometheus::BuildCounter()
           .Name("posestream_frames_over_share_total")
           .Help(
               "Frames tracked at low priority because their identity was "
               "using more than its part of the workers")
           .Register(*registry_)
           .Add({});
  particles_shed_ = &prometheus::BuildCounter()
                         .Name("posestream_particles_shed_total")
                         .Help("Particles left out of those frames, summed")
                         .Register(*registry_)
                         .Add({});
  reacquisitions_ = &prometheus::BuildCounter()
                         .Name("posestream_reacquisitions_total")
                         .Help(
                             "Lost tracks found again (REACQUIRING -> "
                             "TRACKING)")
                         .Register(*registry_)
                         .Add({});
  frames_by_state_ = &prometheus::BuildCounter()
                          .Name("posestream_frames_by_track_state_total")
                          .Help("Frames answered, by the answer's track state")
                          .Register(*registry_);
  auto& by_state =
      prometheus::BuildGauge()
          .Name("posestream_sessions_by_track_state")
          .Help(
              "Sessions by the track state of their last answer (refreshed "
              "at create, close and every reap interval)")
          .Register(*registry_);
  for (const core::TrackState state :
       {core::TrackState::kTracking, core::TrackState::kLost,
        core::TrackState::kReacquiring}) {
    sessions_by_state_[static_cast<int>(state)] =
        &by_state.Add({{"state", core::TrackStateName(state)}});
  }
  auto& latency = prometheus::BuildHistogram()
                      .Name("posestream_stage_latency_seconds")
                      .Help("Time per frame in each stage")
                      .Register(*registry_);
  decode_ = &latency.Add({{"stage", "decode"}}, LatencyBuckets());
  evidence_ = &latency.Add({{"stage", "evidence"}}, LatencyBuckets());
  filter_ = &latency.Add({{"stage", "filter"}}, LatencyBuckets());
  total_ = &latency.Add({{"stage", "total"}}, LatencyBuckets());
  // The name Prometheus' own client libraries give it, so that existing
  // dashboards and alerts find it.
  resident_bytes_ = &prometheus::BuildGauge()
                         .Name("process_resident_memory_bytes")
                         .Help("Resident memory size of the server process")
                         .Register(*registry_)
                         .Add({});
  auto& snapshot_seconds =
      prometheus::BuildHistogram()
          .Name("posestream_snapshot_seconds")
          .Help(
              "Per snapshot: the frame's time to hand it to the writer "
              "(phase capture), the store's time to write it (phase write)")
          .Register(*registry_);
  snapshot_capture_ =
      &snapshot_seconds.Add({{"phase", "capture"}}, SnapshotBuckets());
  snapshot_write_ =
      &snapshot_seconds.Add({{"phase", "write"}}, SnapshotBuckets());
  snapshots_written_ = &prometheus::BuildCounter()
                            .Name("posestream_snapshots_written_total")
                            .Help("Session snapshots written to the store")
                            .Register(*registry_)
                            .Add({});
  snapshot_bytes_written_ =
      &prometheus::BuildCounter()
           .Name("posestream_snapshot_written_bytes_total")
           .Help("Bytes of session snapshots written to the store")
           .Register(*registry_)
           .Add({});
  snapshot_store_errors_ =
      &prometheus::BuildCounter()
           .Name("posestream_snapshot_store_errors_total")
           .Help(
               "Snapshot store calls that failed (the store unreachable or "
               "refusing), by op: write, remove, read, dropped")
           .Register(*registry_);
  snapshots_refused_ =
      &prometheus::BuildCounter()
           .Name("posestream_snapshots_refused_total")
           .Help("Snapshots refused: damaged, or not fitting this server")
           .Register(*registry_)
           .Add({});
  snapshots_restored_ =
      &prometheus::BuildCounter()
           .Name("posestream_snapshots_restored_total")
           .Help("Sessions resumed from a snapshot (restart or hand-over)")
           .Register(*registry_)
           .Add({});
}

ServerMetrics::~ServerMetrics() = default;

void ServerMetrics::DaemonStop::operator()(MHD_Daemon* daemon) const {
  MHD_stop_daemon(daemon);
}

absl::StatusOr<std::unique_ptr<ServerMetrics>> ServerMetrics::Create(
    const std::string& bind) {
  std::unique_ptr<ServerMetrics> m(new ServerMetrics);
  if (bind.empty()) return m;
  const auto error = [&bind](absl::string_view why) {
    return absl::UnavailableError(
        absl::StrCat("metrics: cannot serve on ", bind, ": ", why));
  };
  // "host:port"; the host may be "[v6]", or empty for every address.
  const size_t colon = bind.rfind(':');
  if (colon == std::string::npos) return error("not host:port");
  std::string host = bind.substr(0, colon);
  const std::string port = bind.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(host.empty() ? nullptr : host.c_str(),
                                 port.c_str(), &hints, &found);
      rc != 0) {
    return error(gai_strerror(rc));
  }
  sockaddr_storage address{};
  std::memcpy(&address, found->ai_addr, found->ai_addrlen);
  const bool v6 = found->ai_family == AF_INET6;
  freeaddrinfo(found);

  errno = 0;
  m->daemon_.reset(MHD_start_daemon(
      MHD_USE_AUTO_INTERNAL_THREAD | MHD_USE_ERROR_LOG |
          (v6 ? MHD_USE_IPv6 : 0),
      /*port=*/0, /*apc=*/nullptr, /*apc_cls=*/nullptr, &AnswerHttp, m.get(),
      MHD_OPTION_SOCK_ADDR, reinterpret_cast<sockaddr*>(&address),
      MHD_OPTION_THREAD_STACK_SIZE, kHttpThreadStackBytes,
      MHD_OPTION_CONNECTION_LIMIT, kMaxHttpConnections,
      MHD_OPTION_CONNECTION_TIMEOUT, kHttpConnectionTimeoutSeconds,
      MHD_OPTION_EXTERNAL_LOGGER, &LogHttpError, nullptr, MHD_OPTION_END));
  if (m->daemon_ == nullptr)
    return error(errno != 0 ? std::strerror(errno) : "libmicrohttpd refused");
  const MHD_DaemonInfo* info =
      MHD_get_daemon_info(m->daemon_.get(), MHD_DAEMON_INFO_BIND_PORT);
  m->port_ = info != nullptr ? info->port : 0;
  return m;
}

void ServerMetrics::RecordFrame(const core::FrameResult& r) {
  frames_->Increment();
  evaluated_->Increment(r.estimate.particles_evaluated);
  pruned_->Increment(r.estimate.particles_pruned);
  reseeded_->Increment(r.estimate.particles_reseeded);
  if (r.quality.reacquired) reacquisitions_->Increment();
  frames_by_state_->Add({{"state", core::TrackStateName(r.quality.state)}})
      .Increment();
  decode_->Observe(1e-6 * r.decode_us);
  evidence_->Observe(1e-6 * r.evidence_us);
  filter_->Observe(1e-6 * r.filter_us);
  total_->Observe(1e-6 * r.total_us);
}

void ServerMetrics::RecordShedding(int particles) {
  frames_shed_->Increment();
  particles_shed_->Increment(particles);
}

void ServerMetrics::RecordOverShareFrame() { frames_over_share_->Increment(); }

void ServerMetrics::RecordFrameError(const std::string& reason) {
  errors_->Add({{"reason", reason}}).Increment();
}
void ServerMetrics::RecordUnauthenticated() { unauthenticated_->Increment(); }
void ServerMetrics::RecordLimitRefusal(const std::string& limit) {
  limit_refusals_->Add({{"limit", limit}}).Increment();
}
void ServerMetrics::RecordStreamSuperseded() { superseded_->Increment(); }
void ServerMetrics::SetActiveSessions(int n) { sessions_->Set(n); }
void ServerMetrics::SetSessionsByTrackState(const std::array<int, 3>& count) {
  for (int i = 0; i < 3; ++i) sessions_by_state_[i]->Set(count[i]);
}
void ServerMetrics::SetOpenStreams(int n) { streams_->Set(n); }
void ServerMetrics::RecordSnapshotCaptured(double seconds) {
  snapshot_capture_->Observe(seconds);
}
void ServerMetrics::RecordSnapshotWritten(double seconds, std::size_t bytes) {
  snapshots_written_->Increment();
  snapshot_bytes_written_->Increment(static_cast<double>(bytes));
  snapshot_write_->Observe(seconds);
}
void ServerMetrics::RecordSnapshotStoreError(const std::string& op) {
  snapshot_store_errors_->Add({{"op", op}}).Increment();
}
void ServerMetrics::RecordSnapshotRefused() { snapshots_refused_->Increment(); }
void ServerMetrics::RecordSnapshotRestored() {
  snapshots_restored_->Increment();
}

int ServerMetrics::port() const { return port_; }

std::string ServerMetrics::Text() const {
  resident_bytes_->Set(ResidentBytes());
  return prometheus::TextSerializer().Serialize(registry_->Collect());
}

}  // namespace posestream::server
