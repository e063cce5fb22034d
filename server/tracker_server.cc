#include "server/tracker_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include <filesystem>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/support/text_file.h"
#include "core/tracking/particle_filter.h"
#include "server/directory_snapshot_store.h"
#include "server/log.h"
#include "server/process_memory.h"
#include "server/redis_snapshot_store.h"

namespace posestream::server {
namespace {

// The listening port's credentials: TLS from PEM files, or plaintext.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const TrackerServer::Options& o) {
  if (o.tls_cert_file.empty()) return grpc::InsecureServerCredentials();
  constexpr std::size_t kMaxPemBytes = 1 << 20;
  absl::StatusOr<std::string> cert =
      core::ReadTextFile(o.tls_cert_file, kMaxPemBytes);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key =
      core::ReadTextFile(o.tls_key_file, kMaxPemBytes);
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (!o.tls_client_ca_file.empty()) {
    absl::StatusOr<std::string> ca =
        core::ReadTextFile(o.tls_client_ca_file, kMaxPemBytes);
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request =
        GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

// The store the options name, or null for none.
absl::StatusOr<std::unique_ptr<SnapshotStore>> OpenSnapshotStore(
    const SessionManager::Options& o) {
  if (!o.snapshot_dir.empty()) {
    DirectorySnapshotStore::Options d;
    d.dir = o.snapshot_dir;
    d.max_bytes = o.max_snapshot_bytes;
    return DirectorySnapshotStore::Create(d);
  }
  if (o.snapshot_store.empty()) return nullptr;
  RedisSnapshotStore::Options r;
  r.url = o.snapshot_store;
  r.key_prefix = o.snapshot_key_prefix;
  // A snapshot is worth keeping as long as its session would have lived.
  r.expiry = o.session_ttl;
  r.timeout = o.snapshot_store_timeout;
  r.max_bytes = o.max_snapshot_bytes;
  absl::StatusOr<std::unique_ptr<RedisSnapshotStore>> redis =
      RedisSnapshotStore::Create(r);
  if (!redis.ok()) return redis.status();
  // Not fatal: the server serves without it, and reconnects.
  const absl::Status up = (*redis)->Ping();
  LogLine(absl::StrCat("snapshots in ", (*redis)->Describe(), ", keys ",
                       r.key_prefix, "ID, expiry ", r.expiry.count(), " ms",
                       up.ok() ? "" : " (not reachable yet)"));
  return std::unique_ptr<SnapshotStore>(std::move(*redis));
}

}  // namespace

absl::StatusOr<std::map<std::string, core::MotionModel>> LoadModelDirectory(
    const std::string& dir) {
  std::map<std::string, core::MotionModel> models;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return absl::NotFoundError(absl::StrCat(dir, ": not a directory"));
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".model") continue;
    absl::StatusOr<core::MotionModel> m =
        core::LoadMotionModel(e.path().string());
    if (!m.ok()) return m.status();
    if (!m->LearnedFromImages()) {
      LogLine(absl::StrCat(
          "warning: model ", e.path().stem().string(),
          " was trained from ground truth alone (no training videos): its "
          "criterion II bounds are defaults and its body shape is unfitted, "
          "so it tracks far worse; retrain with `posestream train --dataset`",
          m->training.empty() ? "" : absl::StrCat(" (", m->training, ")")));
    }
    if (m->dynamics.travel_heading_agreement <
        core::ParticleFilter::Options::kMinTravelAgreement) {
      LogLine(absl::StrCat(
          "note: model ", e.path().stem().string(),
          " does not say that its walker faces where they go (trained by an "
          "older version, or an activity without travel): its headings follow "
          "the paper's random walk; retraining adds it"));
    }
    if (m->max_pelvis_offset_mm <= 0) {
      LogLine(absl::StrCat(
          "note: model ", e.path().stem().string(),
          " does not say how far its walker's pelvis stands off their feet "
          "(trained by an older version): ICPF does without that test; "
          "retraining adds it"));
    }
    models[e.path().stem().string()] = std::move(*m);
  }
  return models;
}

absl::Status TrackerServer::Options::Validate() const {
  if (address.empty()) return absl::InvalidArgumentError("address is empty");
  if (workers < 0 || workers > 256)
    return absl::InvalidArgumentError("workers must be in 0..256");
  if (create_nice != kCreateNiceAuto && (create_nice < 0 || create_nice > 19))
    return absl::InvalidArgumentError(
        "create_nice must be in 0..19, or -1 for 19 with a frame budget and 0 "
        "without");
  if (over_share_nice < 0 || over_share_nice > 19)
    return absl::InvalidArgumentError("over_share_nice must be in 0..19");
  if (max_pending_creates < 1 || max_pending_creates > 1000)
    return absl::InvalidArgumentError(
        "max_pending_creates must be in 1..1000");
  if (max_message_bytes < 1024)
    return absl::InvalidArgumentError(
        "max_message_bytes must be at least 1024");
  if (reap_interval.count() < 1)
    return absl::InvalidArgumentError("reap_interval must be positive");
  if (tls_cert_file.empty() != tls_key_file.empty())
    return absl::InvalidArgumentError(
        "give both tls_cert and tls_key, or neither");
  if (!tls_client_ca_file.empty() && tls_cert_file.empty())
    return absl::InvalidArgumentError(
        "tls_client_ca needs tls_cert and tls_key");
  if (http2_stream_window_kb != 0 &&
      (http2_stream_window_kb < 64 || http2_stream_window_kb > 65536))
    return absl::InvalidArgumentError(
        "http2_stream_window_kb must be 0 or in 64..65536");
  if (quota_pause.count() < 0 || quota_pause.count() > 60000)
    return absl::InvalidArgumentError("quota_pause must be in 0..60000 ms");
  if (absl::Status s = frame_quota.Validate(); !s.ok()) return s;
  if (absl::Status s = create_quota.Validate(); !s.ok()) return s;
  return sessions.Validate();
}

absl::StatusOr<std::unique_ptr<TrackerServer>> TrackerServer::Start(
    const Options& options, std::map<std::string, core::MotionModel> models) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  std::unique_ptr<TrackerServer> t(new TrackerServer);
  absl::StatusOr<std::unique_ptr<ServerMetrics>> metrics =
      ServerMetrics::Create(options.metrics_address);
  if (!metrics.ok()) return metrics.status();
  t->metrics_ = std::move(*metrics);
  const int workers =
      options.workers > 0
          ? options.workers
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  SessionManager::Options sessions = options.sessions;
  if (sessions.session_threads == 0) sessions.session_threads = workers;
  absl::StatusOr<std::unique_ptr<SnapshotStore>> store =
      OpenSnapshotStore(sessions);
  if (!store.ok()) return store.status();
  t->snapshots_ = *store != nullptr;
  t->sessions_ = std::make_unique<SessionManager>(
      sessions, std::move(models), t->metrics_.get(), std::move(*store));
  if (t->snapshots_ && sessions.restore_on_start) {
    const int restored = t->sessions_->RestoreSnapshots();
    LogLine(absl::StrCat("restored ", restored, " sessions from ",
                         t->sessions_->snapshot_store_name()));
  }
  t->workers_ = std::make_unique<WorkerPool>(WorkerPool::Options{
      .threads = workers, .over_share_nice = options.over_share_nice});
  t->creation_nice_ = options.create_nice != Options::kCreateNiceAuto
                          ? options.create_nice
                      : options.sessions.budget.enabled() ? 19
                                                          : 0;
  t->creators_ = std::make_unique<WorkerPool>(1, t->creation_nice_);
  if (!options.auth_token_file.empty()) {
    absl::StatusOr<TokenAuthenticator> auth =
        TokenAuthenticator::FromFile(options.auth_token_file);
    if (!auth.ok()) return auth.status();
    t->authenticator_ = std::make_unique<TokenAuthenticator>(std::move(*auth));
  }
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      ServerCredentialsFor(options);
  if (!credentials.ok()) return credentials.status();
  t->frame_quota_ = std::make_unique<IdentityRateQuota>(options.frame_quota);
  t->create_quota_ = std::make_unique<IdentityRateQuota>(options.create_quota);
  t->service_ = std::make_unique<PoseTrackerService>(
      t->sessions_.get(), t->workers_.get(), t->creators_.get(),
      options.max_pending_creates, t->metrics_.get(), t->authenticator_.get(),
      t->frame_quota_.get(), t->create_quota_.get(), options.quota_pause);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.address, *credentials, &t->port_);
  builder.RegisterService(t->service_.get());
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.AddChannelArgument(
      GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
      static_cast<int>(options.min_ping_interval.count()));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 2);
  if (options.http2_stream_window_kb > 0) {
    // The lookahead is the initial and, without BDP probing, the target
    // window of every stream.
    builder.AddChannelArgument(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES,
                               options.http2_stream_window_kb * 1024);
  }
  t->server_ = builder.BuildAndStart();
  if (!t->server_ || t->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", options.address));
  }
  t->server_->GetHealthCheckService()->SetServingStatus(true);
  t->reaper_ = std::thread([raw = t.get(), interval = options.reap_interval] {
    raw->ReapLoop(interval);
  });
  return t;
}

void TrackerServer::ReapLoop(std::chrono::milliseconds interval) {
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, interval, [this] { return stopping_; })) {
    lock.unlock();
    if (const int reaped =
            sessions_->ReapIdle(std::chrono::steady_clock::now());
        reaped > 0) {
      ReleaseFreedMemory();
      LogLine(absl::StrCat("dropped ", reaped, " idle session(s)"));
    }
    ReleasePendingMemory();
    metrics_->SetActiveSessions(sessions_->active_sessions());
    metrics_->SetSessionsByTrackState(sessions_->sessions_by_track_state());
    lock.lock();
  }
}

void TrackerServer::BeginDrain() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (drained_) return;
    drained_ = true;
  }
  server_->GetHealthCheckService()->SetServingStatus(false);
  service_->BeginDrain();
}

void TrackerServer::Shutdown(std::chrono::milliseconds grace) {
  BeginDrain();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (shut_down_) return;
    shut_down_ = true;
    stopping_ = true;
  }
  cv_.notify_all();
  // Give open streams the grace to answer their frame in flight and end,
  // creations under way the grace to finish (so that their sessions are in
  // the snapshots) and paused refusals their answer; then stop at once.
  // (gRPC's own Shutdown(deadline) waits for the whole deadline with callback
  // services even when nothing is open.)
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while ((service_->open_streams() > 0 || service_->pending_creates() > 0 ||
          !service_->delayed_calls_done()) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Streams have ended or stopped taking frames: every session's state is
  // final, and the next server on the same directory continues from it.
  if (snapshots_) {
    LogLine(absl::StrCat("wrote ", sessions_->SaveSnapshots(),
                         " session snapshots"));
  }
  server_->Shutdown(std::chrono::system_clock::now());
  if (reaper_.joinable()) reaper_.join();
}

TrackerServer::~TrackerServer() {
  // A server whose Start failed part-way has nothing to shut down.
  if (server_) Shutdown(std::chrono::milliseconds(0));
  // gRPC's Shutdown has waited for every call, creations included.
  creators_.reset();
  workers_.reset();  // finish queued frames before the service goes
}

}  // namespace posestream::server
