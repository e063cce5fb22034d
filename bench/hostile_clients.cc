#include "bench/hostile_clients.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <memory>
#include <random>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"

namespace posestream::bench {
namespace {

std::string CodeName(grpc::StatusCode code) {
  // gRPC's and Abseil's codes are the same numbers.
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
}

std::chrono::system_clock::time_point In(absl::Duration d) {
  return absl::ToChronoTime(absl::Now() + d);
}

// What every client thread shares: the options, the end, the counts.
class Run {
 public:
  explicit Run(const HostileClientsOptions& o)
      : options(o), end_(absl::Now() + o.duration) {}
  const HostileClientsOptions& options;
  bool Running() const { return absl::Now() < end_; }
  absl::Duration Left() const {
    return std::max(absl::ZeroDuration(), end_ - absl::Now());
  }
  void Add(const std::string& kind, const std::string& event, int64_t n = 1) {
    if (n == 0) return;
    absl::MutexLock lock(&mu_);
    report_.counts[kind][event] += n;
  }
  HostileReport Report() {
    absl::MutexLock lock(&mu_);
    return report_;
  }

 private:
  const absl::Time end_;
  absl::Mutex mu_;
  HostileReport report_ ABSL_GUARDED_BY(mu_);
};

// One client: its own connection and session id.
class Client {
 public:
  Client(Run& run, std::string kind, std::string id,
         std::unique_ptr<client::Connection> connection)
      : run_(run),
        kind_(std::move(kind)),
        id_(std::move(id)),
        connection_(std::move(connection)),
        request_(run.options.request) {
    request_.set_session_id(id_);
  }

  // Creates `id` (this client's own unless given); a refusal is counted and
  // tried again after a pause, until the run ends.
  // Counts a stream's end and its frames; a session the server no longer
  // has (reaped, or lost with a restart) is created again.
  void Ended(const grpc::Status& st, int64_t written) {
    run_.Add(kind_, "frames written", written);
    run_.Add(kind_, "stream end " + CodeName(st.error_code()));
    if (st.error_code() == grpc::StatusCode::NOT_FOUND) Create(true);
  }

  bool Create(bool retry, const std::string& id = "") {
    if (!id.empty()) request_.set_session_id(id);
    do {
      grpc::ClientContext ctx;
      ctx.set_deadline(In(absl::Seconds(30)));
      connection_->Prepare(&ctx, request_.session_id());
      v1::Session session;
      const grpc::Status st =
          connection_->tracker()->CreateSession(&ctx, request_, &session);
      run_.Add(kind_, "create " + CodeName(st.error_code()));
      if (st.ok()) return true;
      if (retry) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    } while (retry && run_.Running());
    return false;
  }

  void Close(const std::string& id) {
    grpc::ClientContext ctx;
    ctx.set_deadline(In(absl::Seconds(30)));
    connection_->Prepare(&ctx, id);
    v1::CloseSessionRequest r;
    r.set_session_id(id);
    v1::Session session;
    const grpc::Status st =
        connection_->tracker()->CloseSession(&ctx, r, &session);
    run_.Add(kind_, "close " + CodeName(st.error_code()));
  }

  // The next frame of this client's session: indices always increase, so that
  // admitted frames are tracked rather than refused as out of order.
  v1::Frame NextFrame(const std::string& jpeg) {
    v1::Frame f;
    f.set_frame_index(next_index_++);
    f.set_jpeg(jpeg);
    return f;
  }
  const std::string& Jpeg() const {
    const std::vector<std::string>& frames = run_.options.frames;
    return frames[next_index_ % frames.size()];
  }

  // Writes frames and never reads; the stream is cancelled after the hold
  // (by then HTTP/2 flow control has long stopped the writes).
  void NeverRead() {
    if (!Create(true)) return;
    while (run_.Running()) {
      grpc::ClientContext ctx;
      connection_->Prepare(&ctx, id_);
      auto stream = connection_->tracker()->Track(&ctx);
      run_.Add(kind_, "stream");
      absl::Notification done;
      std::thread canceller([&] {
        done.WaitForNotificationWithTimeout(
            std::min(run_.options.non_reader_hold, run_.Left()));
        ctx.TryCancel();
      });
      int64_t written = 0;
      while (run_.Running() && stream->Write(NextFrame(Jpeg()))) ++written;
      done.Notify();
      canceller.join();
      const grpc::Status st = stream->Finish();
      Ended(st, written);
    }
    Close(id_);
  }

  // Opens a stream, writes 1-3 frames and cancels it at a random moment
  // within `cancel_within`: before, while or after its frames are tracked.
  void CancelMidFrame(uint64_t seed) {
    if (!Create(true)) return;
    std::mt19937_64 rng(seed);
    const int64_t within_us =
        std::max<int64_t>(1, absl::ToInt64Microseconds(run_.options.cancel_within));
    while (run_.Running()) {
      grpc::ClientContext ctx;
      connection_->Prepare(&ctx, id_);
      auto stream = connection_->tracker()->Track(&ctx);
      const int frames = 1 + static_cast<int>(rng() % 3);
      int written = 0;
      while (written < frames && stream->Write(NextFrame(Jpeg()))) ++written;
      std::this_thread::sleep_for(
          std::chrono::microseconds(static_cast<int64_t>(rng() % within_us)));
      ctx.TryCancel();
      const grpc::Status st = stream->Finish();
      Ended(st, written);
    }
    Close(id_);
  }

  // Writes maximum-size frames as fast as the server takes them and reads
  // every answer on another thread, so that it is never its own brake.
  void Flood(const std::vector<std::string>& big_frames) {
    if (!Create(true)) return;
    while (run_.Running()) {
      grpc::ClientContext ctx;
      connection_->Prepare(&ctx, id_);
      // The answers of the frames already sent are waited for after the run,
      // but not for ever: a server under TSan took ten minutes over one
      // (docs/RELIABILITY.md, session 21).
      ctx.set_deadline(In(run_.Left() + absl::Seconds(60)));
      auto stream = connection_->tracker()->Track(&ctx);
      run_.Add(kind_, "stream");
      std::map<std::string, int64_t> answers;
      std::thread reader([&] {
        v1::PoseEstimate e;
        while (stream->Read(&e)) {
          ++answers["answer " +
                    CodeName(static_cast<grpc::StatusCode>(e.error().code()))];
        }
      });
      int64_t written = 0;
      while (run_.Running() &&
             stream->Write(
                 NextFrame(big_frames[next_index_ % big_frames.size()]))) {
        ++written;
      }
      stream->WritesDone();
      reader.join();
      const grpc::Status st = stream->Finish();
      for (const auto& [event, n] : answers) run_.Add(kind_, event, n);
      Ended(st, written);
    }
    Close(id_);
  }

  // Creates `churn_batch` sessions, then closes the ones it got, with no
  // pause: per-identity and server-wide limits refuse the excess.
  void Churn() {
    int64_t n = 0;
    while (run_.Running()) {
      std::vector<std::string> created;
      for (int b = 0; b < run_.options.churn_batch && run_.Running(); ++b) {
        const std::string id = absl::StrCat(id_, "-", n++);
        if (Create(false, id)) created.push_back(id);
      }
      for (const std::string& id : created) Close(id);
    }
  }

 private:
  Run& run_;
  const std::string kind_, id_;
  std::unique_ptr<client::Connection> connection_;
  v1::CreateSessionRequest request_;
  int64_t next_index_ = 0;
};

// Real frames padded with zeros after their end-of-image marker to exactly
// `bytes` (decoders stop at the marker), and one a byte over.
std::vector<std::string> BigFrames(const std::vector<std::string>& frames,
                                   int bytes) {
  std::vector<std::string> big;
  for (size_t i = 0; i < std::min<size_t>(frames.size(), 15); ++i) {
    std::string f = frames[i];
    if (f.size() < static_cast<size_t>(bytes)) f.resize(bytes, '\0');
    big.push_back(std::move(f));
  }
  std::string over = big.front();
  over.resize(static_cast<size_t>(bytes) + 1, '\0');
  big.push_back(std::move(over));
  return big;
}

}  // namespace

absl::Status HostileClientsOptions::Validate() const {
  if (frames.empty()) return absl::InvalidArgumentError("no frames to send");
  if (std::min({non_readers, cancellers, flooders, churners}) < 0 ||
      non_readers + cancellers + flooders + churners == 0) {
    return absl::InvalidArgumentError(
        "the client counts must be >= 0, and not all 0");
  }
  if (max_frame_bytes < 1) {
    return absl::InvalidArgumentError("max_frame_bytes must be positive");
  }
  if (churn_batch < 1) {
    return absl::InvalidArgumentError("churn_batch must be at least 1");
  }
  if (duration <= absl::ZeroDuration() ||
      non_reader_hold <= absl::ZeroDuration() ||
      cancel_within < absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        "duration and non_reader_hold must be positive, cancel_within >= 0");
  }
  return absl::OkStatus();
}

std::string HostileReport::ToJson() const {
  std::string out = "{";
  for (auto kind = counts.begin(); kind != counts.end(); ++kind) {
    absl::StrAppend(&out, kind == counts.begin() ? "" : ",", "\n  \"",
                    kind->first, "\": {");
    for (auto e = kind->second.begin(); e != kind->second.end(); ++e) {
      absl::StrAppend(&out, e == kind->second.begin() ? "" : ", ", "\"",
                      e->first, "\": ", e->second);
    }
    out += "}";
  }
  return out + "\n}\n";
}

absl::StatusOr<HostileReport> RunHostileClients(
    const HostileClientsOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  Run run(options);
  // Built before the clock matters: 16 copies of the frame size each.
  const std::vector<std::string> big =
      options.flooders > 0 ? BigFrames(options.frames, options.max_frame_bytes)
                           : std::vector<std::string>{};
  std::vector<std::unique_ptr<Client>> clients;
  const auto add = [&](const std::string& kind, int count,
                       const client::ClientSecurity& security) -> absl::Status {
    for (int i = 0; i < count; ++i) {
      absl::StatusOr<std::unique_ptr<client::Connection>> c =
          client::Connection::Open(options.server, security);
      if (!c.ok()) return c.status();
      clients.push_back(std::make_unique<Client>(
          run, kind, absl::StrCat(options.id_prefix, "-", kind, "-", i),
          std::move(*c)));
    }
    return absl::OkStatus();
  };
  for (auto [kind, count, security] :
       {std::tuple{"non_reader", options.non_readers,
                   &options.non_reader_security},
        {"canceller", options.cancellers, &options.canceller_security},
        {"flooder", options.flooders, &options.flooder_security},
        {"churner", options.churners, &options.churner_security}}) {
    if (absl::Status s = add(kind, count, *security); !s.ok()) return s;
  }
  std::vector<std::thread> threads;
  int i = 0;
  for (int k = 0; k < options.non_readers; ++k, ++i)
    threads.emplace_back([&c = *clients[i]] { c.NeverRead(); });
  for (int k = 0; k < options.cancellers; ++k, ++i) {
    threads.emplace_back(
        [&c = *clients[i], seed = options.seed + k] { c.CancelMidFrame(seed); });
  }
  for (int k = 0; k < options.flooders; ++k, ++i)
    threads.emplace_back([&c = *clients[i], &big] { c.Flood(big); });
  for (int k = 0; k < options.churners; ++k, ++i)
    threads.emplace_back([&c = *clients[i]] { c.Churn(); });
  for (std::thread& t : threads) t.join();
  return run.Report();
}

}  // namespace posestream::bench
