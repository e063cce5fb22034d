#include "client/replay_command.h"

#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/frame_streamer.h"
#include "client/html_report.h"
#include "client/latency_summary.h"
#include "client/overlay.h"
#include "client/replay_setup.h"
#include "core/formats/jpeg_decoder.h"
#include "core/support/text_file.h"
#include "core/tracking/metrics.h"

namespace posestream::client {
namespace {

std::string Text(const core::MeanStd& m) {
  return absl::StrFormat("%.1f (%.1f)", m.mean, m.std);
}

core::Joints JointsOf(const v1::PoseEstimate& e) {
  core::Joints j;
  for (int k = 0; k < core::kNumJoints; ++k)
    j.col(k) = Eigen::Vector3d(e.pose().joints(k).x(), e.pose().joints(k).y(),
                               e.pose().joints(k).z());
  return j;
}

}  // namespace

absl::Status RunReplay(const ReplayOptions& o) {
  if (o.out.empty())
    return absl::InvalidArgumentError("replay: --out is required");
  absl::StatusOr<PreparedReplay> prepared = PrepareReplay(o.source);
  if (!prepared.ok()) return prepared.status();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec)
    return absl::UnavailableError(absl::StrCat(o.out, ": ", ec.message()));
  absl::StatusOr<std::unique_ptr<Connection>> connection =
      Connection::Open(o.source.server, o.source.security);
  if (!connection.ok()) return connection.status();
  // The client names the session, so that every call of it, the create
  // included, carries the same x-session-id for a session-affine proxy.
  if (prepared->request.session_id().empty()) {
    prepared->request.set_session_id(
        absl::StrFormat("replay-%d-%d", getpid(), std::time(nullptr)));
  }
  absl::StatusOr<std::string> id =
      CreateRemoteSession(**connection, prepared->request);
  if (!id.ok()) return id.status();

  StreamOptions so;
  so.rate_fps = o.source.rate_fps;
  so.window = StreamWindow(o.source);
  const bool tty = o.progress && isatty(STDERR_FILENO);
  if (tty) {
    so.progress = [](int done, int total) {
      if (done % 5 != 0 && done != total) return;
      const int bar = 40 * done / total;
      std::fprintf(stderr, "\r[%s%s] %d/%d frames",
                   std::string(bar, '#').c_str(),
                   std::string(40 - bar, ' ').c_str(), done, total);
      if (done == total) std::fputc('\n', stderr);
    };
  }
  const StreamResult result =
      StreamFrames(**connection, *id, prepared->frames, so);
  // A session whose server went away is kept: it lives on in a snapshot.
  if (result.status.code() == absl::StatusCode::kUnavailable ||
      result.status.code() == absl::StatusCode::kInternal)
    return result.status;
  const absl::Status closed = CloseRemoteSession(**connection, *id);
  if (!result.status.ok()) return result.status;
  if (!closed.ok())
    std::fprintf(stderr, "replay: %s\n", std::string(closed.message()).c_str());
  const StreamResult* streamed = &result;

  const core::PoseSequence* truth =
      prepared->trial.ground_truth ? &*prepared->trial.ground_truth : nullptr;
  core::PoseSequence poses;
  core::MetricsAccumulator metrics;
  std::vector<double> latencies, xs, joint_err, latency_series;
  std::vector<std::string> state_shade;  // red where lost, orange reacquiring
  std::map<int, int> errors_by_code;
  std::string per_frame =
      "frame,joint_error_mm,max_joint_error_mm,position_error_mm,mpjpe_mm,"
      "latency_ms,error_code,confidence,track_state,particles_used\n";
  // Answers by the track state the server gave them (a refused frame has
  // none).
  std::map<std::string, int> frames_by_state;
  for (const FrameOutcome& f : streamed->frames) {
    latencies.push_back(f.latency_ms);
    xs.push_back(static_cast<double>(f.frame_index));
    latency_series.push_back(f.latency_ms);
    state_shade.push_back(f.estimate.track_state() == v1::LOST ? "#e06666"
                          : f.estimate.track_state() == v1::REACQUIRING
                              ? "#f6b26b"
                              : "");
    if (f.estimate.has_error()) {
      ++errors_by_code[f.estimate.error().code()];
      joint_err.push_back(NAN);
      absl::StrAppendFormat(&per_frame, "%d,,,,,%.3f,%d,,,\n", f.frame_index,
                            f.latency_ms, f.estimate.error().code());
      continue;
    }
    const core::Joints est = JointsOf(f.estimate);
    std::string state = v1::TrackState_Name(f.estimate.track_state());
    absl::AsciiStrToLower(&state);
    ++frames_by_state[state];
    const std::string quality =
        absl::StrFormat("%.4f,%s,%d", f.estimate.confidence(), state,
                        f.estimate.stats().particles_used());
    poses.Append(f.frame_index, est);
    const core::Joints* t = truth ? truth->Find(f.frame_index) : nullptr;
    if (t) {
      const core::FrameMeasures m = core::MeasureFrame(est, *t);
      metrics.Add(m);
      joint_err.push_back(m.joint_error);
      absl::StrAppendFormat(&per_frame, "%d,%.3f,%.3f,%.3f,%.3f,%.3f,0,%s\n",
                            f.frame_index, m.joint_error, m.max_joint_error,
                            m.position_error, m.mpjpe, f.latency_ms, quality);
    } else {
      joint_err.push_back(NAN);
      absl::StrAppendFormat(&per_frame, "%d,,,,,%.3f,0,%s\n", f.frame_index,
                            f.latency_ms, quality);
    }
  }
  if (absl::Status s = core::WritePoseCsv(o.out + "/poses.csv", poses); !s.ok())
    return s;
  if (absl::Status s = core::WriteTextFile(o.out + "/per_frame.csv", per_frame);
      !s.ok())
    return s;
  const LatencySummary lat = LatencySummary::Of(latencies);
  const int total = static_cast<int>(streamed->frames.size());
  int failed = 0;
  std::string errors_json;
  for (const auto& [code, n] : errors_by_code) {
    failed += n;
    absl::StrAppendFormat(&errors_json, "%s\"%d\": %d",
                          errors_json.empty() ? "" : ", ", code, n);
  }
  const double fps = total / streamed->seconds;
  std::string states_json;
  for (const auto& [state, n] : frames_by_state) {
    absl::StrAppendFormat(&states_json, "%s\"%s\": %d",
                          states_json.empty() ? "" : ", ", state, n);
  }
  const auto rot = metrics.RotationErrorDeg();
  const std::string json = absl::StrFormat(
      "{\n  \"video\": \"%s\",\n  \"server\": \"%s\",\n  \"frames\": %d,\n  "
      "\"frames_failed\": %d,\n"
      "  \"frames_with_truth\": %d,\n  \"joint_error_mm\": %s,\n  "
      "\"max_joint_error_mm\": %s,\n"
      "  \"position_error_mm\": %s,\n  \"rotation_error_deg\": {\"x\": %s, "
      "\"y\": %s, \"z\": %s},\n"
      "  \"mpjpe_mm\": %s,\n  \"latency_ms\": %s,\n  \"frames_per_second\": "
      "%.2f,\n  \"errors_by_code\": {%s},\n  \"track_states\": {%s}\n}\n",
      prepared->trial.id.Stem(), o.source.server, total, failed,
      metrics.count(), core::MeanStdJson(metrics.JointError()),
      core::MeanStdJson(metrics.MaxJointError()),
      core::MeanStdJson(metrics.PositionError()), core::MeanStdJson(rot[0]),
      core::MeanStdJson(rot[1]), core::MeanStdJson(rot[2]),
      core::MeanStdJson(metrics.Mpjpe()), lat.Json(), fps, errors_json,
      states_json);
  if (absl::Status s = core::WriteTextFile(o.out + "/metrics.json", json);
      !s.ok())
    return s;

  HtmlReport report(
      absl::StrCat("posestream replay: ", prepared->trial.id.subject, " ",
                   prepared->trial.id.Stem()));
  report.Paragraph(
      absl::StrFormat("%d frames through %s, %.1f frames/s, %d refused.", total,
                      o.source.server, fps, failed));
  report.Table(
      "Accuracy (mm, degrees; mean (std) over frames with ground truth)",
      {{"joint error", Text(metrics.JointError())},
       {"max joint error", Text(metrics.MaxJointError())},
       {"position error", Text(metrics.PositionError())},
       {"MPJPE", Text(metrics.Mpjpe())},
       {"rotation error x / y / z",
        absl::StrFormat("%.1f / %.1f / %.1f", rot[0].mean, rot[1].mean,
                        rot[2].mean)}});
  report.Table("Latency from send to answer (ms)",
               {{"p50", absl::StrFormat("%.2f", lat.p50)},
                {"p90", absl::StrFormat("%.2f", lat.p90)},
                {"p99", absl::StrFormat("%.2f", lat.p99)},
                {"max", absl::StrFormat("%.2f", lat.max)}});
  report.Table("Track state (from the image alone)",
               {{"tracking", absl::StrCat(frames_by_state["tracking"])},
                {"lost", absl::StrCat(frames_by_state["lost"])},
                {"reacquiring", absl::StrCat(frames_by_state["reacquiring"])}});
  report.LinePlot(
      "Joint error per frame (shaded: red lost, orange reacquiring)",
      "joint error (mm)", xs, {{"joint error", joint_err}}, 45, state_shade);
  report.LinePlot("Latency per frame", "latency (ms)", xs,
                  {{"latency", latency_series}}, 16.7);
  // A few frames with the truth (green) and the estimate (red) drawn over them.
  absl::StatusOr<core::Camera> camera =
      core::Camera::Create(prepared->trial.calibration);
  core::JpegDecoder decoder({});
  for (int k = 0; k < 4 && camera.ok() && total > 0; ++k) {
    const int i = std::min(total - 1, k * total / 4 + total / 8);
    absl::StatusOr<cv::Mat> image = decoder.Decode(prepared->frames.jpeg[i]);
    if (!image.ok()) continue;
    const FrameOutcome& f = streamed->frames[i];
    if (const core::Joints* t = truth ? truth->Find(f.frame_index) : nullptr)
      DrawSkeleton(*camera, *t, {60, 220, 60}, &*image);
    if (!f.estimate.has_error())
      DrawSkeleton(*camera, JointsOf(f.estimate), {60, 60, 230}, &*image);
    std::vector<uint8_t> buf;
    cv::imencode(".jpg", *image, buf, {cv::IMWRITE_JPEG_QUALITY, 80});
    report.Image(
        absl::StrCat("frame ", f.frame_index, ": truth green, estimate red"),
        std::string(buf.begin(), buf.end()));
  }
  if (absl::Status s =
          core::WriteTextFile(o.out + "/report.html", report.Html());
      !s.ok())
    return s;
  std::printf(
      "%s via %s: %d frames (%d refused), joint error %.1f mm (max %.1f), "
      "position %.1f mm; "
      "%.1f frames/s, latency p50 %.2f p99 %.2f ms -> %s/report.html\n",
      prepared->trial.id.Stem().c_str(), o.source.server.c_str(), total, failed,
      metrics.JointError().mean, metrics.MaxJointError().mean,
      metrics.PositionError().mean, fps, lat.p50, lat.p99, o.out.c_str());
  return absl::OkStatus();
}

}  // namespace posestream::client
