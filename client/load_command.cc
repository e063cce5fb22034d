#include "client/load_command.h"

#include <unistd.h>

#include <cstdio>
#include <map>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/frame_streamer.h"
#include "client/latency_summary.h"
#include "client/replay_setup.h"
#include "core/support/text_file.h"

namespace posestream::client {

absl::Status RunLoad(const LoadOptions& o) {
  if (o.sessions < 1 || o.sessions > 1000)
    return absl::InvalidArgumentError("load: --sessions must be in 1..1000");
  if (o.frames < 1)
    return absl::InvalidArgumentError("load: --frames must be positive");
  if (o.json.empty())
    return absl::InvalidArgumentError("load: --json is required");
  absl::StatusOr<PreparedReplay> prepared = PrepareReplay(o.source);
  if (!prepared.ok()) return prepared.status();
  JpegFrames& frames = prepared->frames;
  if (static_cast<int>(frames.jpeg.size()) >
      o.frames) {  // shorter than the video
    frames.jpeg.resize(o.frames);
    frames.indices.resize(o.frames);
  }
  struct PerSession {
    std::string id;
    absl::Status status;
    StreamResult result;
  };
  std::vector<PerSession> runs(o.sessions);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int k = 0; k < o.sessions; ++k) {
    threads.emplace_back([&, k] {
      absl::StatusOr<std::unique_ptr<Connection>> connection =
          Connection::Open(o.source.server, o.source.security);
      if (!connection.ok()) {
        runs[k].status = connection.status();
        return;
      }
      v1::CreateSessionRequest request = prepared->request;
      request.set_session_id(absl::StrFormat("load-%d-%d", getpid(), k));
      absl::StatusOr<std::string> id =
          CreateRemoteSession(**connection, request);
      if (!id.ok()) {
        runs[k].status = id.status();
        return;
      }
      runs[k].id = *id;
      StreamOptions so;
      so.rate_fps = o.source.rate_fps;
      so.window = StreamWindow(o.source);
      so.total_frames = o.frames;
      runs[k].result = StreamFrames(**connection, *id, frames, so);
      runs[k].status = runs[k].result.status;
      // A session whose server went away is kept: it lives on in a snapshot.
      if (runs[k].status.code() != absl::StatusCode::kUnavailable &&
          runs[k].status.code() != absl::StatusCode::kInternal)
        CloseRemoteSession(**connection, *id).IgnoreError();
    });
  }
  for (std::thread& t : threads) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();

  std::vector<double> all;
  std::map<int, int> errors;
  int64_t total = 0, failed = 0;
  int reconnects = 0;
  std::string per_session;
  std::string latency_rows = "session,frame_index,sent_s,latency_ms\n";
  std::printf("%-22s %8s %8s %10s %9s %9s\n", "session", "frames", "failed",
              "frames/s", "p50 ms", "p99 ms");
  for (const PerSession& r : runs) {
    std::vector<double> lat;
    int bad = 0;
    for (const FrameOutcome& f : r.result.frames) {
      absl::StrAppendFormat(
          &latency_rows, "%s,%d,%.4f,%.3f\n", r.id, f.frame_index,
          std::chrono::duration<double>(f.sent_at - start).count(),
          f.latency_ms);
      lat.push_back(f.latency_ms);
      all.push_back(f.latency_ms);
      if (f.estimate.has_error()) {
        ++bad;
        ++errors[f.estimate.error().code()];
      }
    }
    if (!r.status.ok()) {
      ++errors[static_cast<int>(r.status.code())];
      bad += o.frames -
             static_cast<int>(r.result.frames.size());  // frames never answered
    }
    total += static_cast<int64_t>(r.result.frames.size());
    reconnects += r.result.reconnects;
    failed += bad;
    const LatencySummary s = LatencySummary::Of(lat);
    const double fps =
        r.result.seconds > 0 ? r.result.frames.size() / r.result.seconds : 0;
    std::printf(
        "%-22s %8zu %8d %10.1f %9.2f %9.2f%s\n", r.id.c_str(),
        r.result.frames.size(), bad, fps, s.p50, s.p99,
        r.status.ok() ? "" : absl::StrCat("  ", r.status.message()).c_str());
    absl::StrAppendFormat(
        &per_session,
        "%s{\"session_id\": \"%s\", \"frames\": %d, \"frames_failed\": %d, "
        "\"frames_per_second\": "
        "%.2f, \"latency_ms\": %s, \"status\": \"%s\"}",
        per_session.empty() ? "" : ",\n    ", r.id, r.result.frames.size(), bad,
        fps, s.Json(),
        r.status.ok() ? "OK" : absl::StatusCodeToString(r.status.code()));
  }
  std::string errors_json;  // by gRPC status code
  for (const auto& [code, n] : errors)
    absl::StrAppendFormat(&errors_json, "%s\"%d\": %d",
                          errors_json.empty() ? "" : ", ", code, n);
  const LatencySummary s = LatencySummary::Of(all);
  const std::string json = absl::StrFormat(
      "{\n  \"sessions\": %d,\n  \"frames_total\": %d,\n  \"frames_failed\": "
      "%d,\n  \"frames_per_second\": %.2f,\n"
      "  \"rate_per_session\": %s,\n  \"latency_ms\": %s,\n  "
      "\"errors_by_code\": {%s},\n  \"reconnects\": %d,\n  "
      "\"per_session\": [\n    %s\n  ]\n}\n",
      o.sessions, total, failed, total / seconds,
      o.source.rate_fps > 0 ? absl::StrFormat("%.1f", o.source.rate_fps)
                            : "\"max\"",
      s.Json(), errors_json, reconnects, per_session);
  if (absl::Status st = core::WriteTextFile(o.json, json); !st.ok()) return st;
  if (!o.latency_csv.empty()) {
    if (absl::Status st = core::WriteTextFile(o.latency_csv, latency_rows);
        !st.ok())
      return st;
  }
  std::printf(
      "%d sessions, %lld frames (%lld failed) in %.1f s: %.1f frames/s, "
      "latency p50 %.2f p90 %.2f p99 %.2f max %.2f ms -> %s\n",
      o.sessions, static_cast<long long>(total), static_cast<long long>(failed),
      seconds, total / seconds, s.p50, s.p90, s.p99, s.max, o.json.c_str());
  return failed == 0 ? absl::OkStatus()
                     : absl::UnavailableError(
                           absl::StrCat("load: ", failed, " frames failed"));
}

}  // namespace posestream::client
