#include "server/session_snapshot.h"

#include <google/protobuf/io/coded_stream.h>
#include <zlib.h>

#include <cstdio>
#include <cstring>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace posestream::server {

uint32_t Crc32(std::string_view bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes at most uInt bytes per call.
  for (std::size_t at = 0; at < bytes.size(); at += 1u << 30) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at),
                static_cast<uInt>(n));
  }
  return static_cast<uint32_t>(crc);
}

uint32_t ModelFingerprint(const core::MotionModel& model) {
  return Crc32(core::SerializeMotionModel(model));
}

std::string EncodeSnapshotFile(const snapshot::v1::SessionSnapshot& snapshot) {
  return EncodeSnapshotFile(snapshot, "");
}

std::string EncodeSnapshotFile(const snapshot::v1::SessionSnapshot& snapshot,
                               absl::string_view create_request) {
  using google::protobuf::io::CodedOutputStream;
  // The request as field 3 after the others: a parser takes fields in any
  // order. The file is built in one buffer (on some hosts each fresh
  // megabyte costs more in page faults than in copying).
  constexpr uint8_t kRequestTag = (3 << 3) | 2;  // field 3, length-delimited
  const std::size_t rest = snapshot.ByteSizeLong();
  const std::size_t request_field =
      create_request.empty()
          ? 0
          : 1 + CodedOutputStream::VarintSize64(create_request.size()) +
                create_request.size();
  const std::size_t length = rest + request_field;
  const std::string prefix =
      absl::StrFormat("posestream-snapshot %d ", kSnapshotVersion);
  const std::string header = absl::StrFormat("%s%08x %d\n", prefix, 0u, length);
  std::string file(header.size() + length, '\0');
  uint8_t* at = reinterpret_cast<uint8_t*>(file.data());
  std::memcpy(at, header.data(), header.size());
  at = snapshot.SerializeWithCachedSizesToArray(at + header.size());
  if (!create_request.empty()) {
    *at++ = kRequestTag;
    at = CodedOutputStream::WriteVarint64ToArray(create_request.size(), at);
    std::memcpy(at, create_request.data(), create_request.size());
  }
  const std::string crc = absl::StrFormat(
      "%08x", Crc32(std::string_view(file).substr(header.size())));
  file.replace(prefix.size(), crc.size(), crc);
  return file;
}

absl::StatusOr<snapshot::v1::SessionSnapshot> DecodeSnapshotFile(
    std::string_view bytes) {
  const std::size_t eol = bytes.find('\n');
  if (eol == std::string_view::npos || eol > 100)
    return absl::DataLossError("not a posestream snapshot (no header line)");
  const std::vector<std::string> header =
      absl::StrSplit(std::string(bytes.substr(0, eol)), ' ');
  int version = 0;
  uint64_t length = 0;
  uint32_t crc = 0;
  if (header.size() != 4 || header[0] != "posestream-snapshot" ||
      !absl::SimpleAtoi(header[1], &version) || header[2].size() != 8 ||
      !absl::SimpleHexAtoi(header[2], &crc) ||
      !absl::SimpleAtoi(header[3], &length)) {
    return absl::DataLossError("not a posestream snapshot (bad header line)");
  }
  if (version != kSnapshotVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("snapshot version ", version, "; this server reads ",
                     kSnapshotVersion));
  }
  const std::string_view payload = bytes.substr(eol + 1);
  if (payload.size() != length) {
    return absl::DataLossError(absl::StrCat("snapshot is ", payload.size(),
                                            " bytes, its header says ", length,
                                            " (truncated?)"));
  }
  if (Crc32(payload) != crc)
    return absl::DataLossError("snapshot checksum does not match (damaged)");
  snapshot::v1::SessionSnapshot s;
  if (!s.ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    return absl::DataLossError("snapshot payload does not parse");
  return s;
}

namespace {

void WriteMonitor(const core::TrackMonitorState& state,
                  snapshot::v1::TrackMonitor* m) {
  m->set_state(static_cast<int>(state.state));
  m->set_bad_streak(state.bad_streak);
  m->set_good_streak(state.good_streak);
  m->set_reacquisitions(state.reacquisitions);
  m->set_frames_lost(state.frames_lost);
}

absl::StatusOr<core::TrackMonitorState> ReadMonitor(
    const snapshot::v1::TrackMonitor& m) {
  if (m.state() < 0 || m.state() > 2)
    return absl::DataLossError("snapshot: unknown track state");
  core::TrackMonitorState state;
  state.state = static_cast<core::TrackState>(m.state());
  state.bad_streak = m.bad_streak();
  state.good_streak = m.good_streak();
  state.reacquisitions = m.reacquisitions();
  state.frames_lost = m.frames_lost();
  return state;
}

}  // namespace

void FillSnapshotState(const core::SessionState& state,
                       snapshot::v1::SessionSnapshot* out) {
  out->set_frames_processed(state.frames_processed);
  out->set_frames_failed(state.frames_failed);
  out->set_last_frame_index(state.last_frame_index);
  snapshot::v1::Box* box = out->mutable_last_silhouette();
  box->set_x(state.last_silhouette.x);
  box->set_y(state.last_silhouette.y);
  box->set_width(state.last_silhouette.width);
  box->set_height(state.last_silhouette.height);
  out->set_person_height_px(state.person_height_px);
  WriteMonitor(state.monitor, out->mutable_monitor());
  WriteMonitor(state.recovery_monitor, out->mutable_recovery_monitor());
  snapshot::v1::FilterState* f = out->mutable_filter();
  const core::FilterState& fs = state.filter;
  f->set_initialised(fs.initialised);
  f->set_steps_taken(fs.steps_taken);
  for (const uint64_t w : fs.rng.words) f->add_rng_words(w);
  f->set_rows(static_cast<int>(fs.particles.rows()));
  f->set_cols(static_cast<int>(fs.particles.cols()));
  f->mutable_particles()->Add(fs.particles.data(),
                              fs.particles.data() + fs.particles.size());
  f->mutable_weights()->Add(fs.weights.data(),
                            fs.weights.data() + fs.weights.size());
  f->set_next_particles(fs.next_particles);
  f->set_travel_clock(fs.observed_travel.clock);
  for (const core::SilhouetteTravel::Point& p : fs.observed_travel.points) {
    f->add_travel_frames(p.frame);
    f->add_travel_floor_mm(p.floor_mm.x());
    f->add_travel_floor_mm(p.floor_mm.y());
  }
}

absl::StatusOr<core::SessionState> SessionStateOf(
    const snapshot::v1::SessionSnapshot& s) {
  const snapshot::v1::FilterState& f = s.filter();
  if (f.rng_words_size() != 4)
    return absl::DataLossError("snapshot: random state is not 4 words");
  if (f.rows() < 1 || f.cols() < 1 || f.rows() > 1000 || f.cols() > 100000 ||
      static_cast<int64_t>(f.rows()) * f.cols() != f.particles_size() ||
      f.weights_size() != f.cols()) {
    return absl::DataLossError("snapshot: particle sizes do not agree");
  }
  core::SessionState state;
  state.frames_processed = s.frames_processed();
  state.frames_failed = s.frames_failed();
  state.last_frame_index = s.last_frame_index();
  state.last_silhouette =
      cv::Rect(s.last_silhouette().x(), s.last_silhouette().y(),
               s.last_silhouette().width(), s.last_silhouette().height());
  state.person_height_px = s.person_height_px();
  absl::StatusOr<core::TrackMonitorState> monitor = ReadMonitor(s.monitor());
  if (!monitor.ok()) return monitor.status();
  state.monitor = *monitor;
  absl::StatusOr<core::TrackMonitorState> recovery =
      s.has_recovery_monitor() ? ReadMonitor(s.recovery_monitor()) : monitor;
  if (!recovery.ok()) return recovery.status();
  state.recovery_monitor = *recovery;
  core::FilterState& fs = state.filter;
  fs.initialised = f.initialised();
  fs.steps_taken = f.steps_taken();
  for (int i = 0; i < 4; ++i) fs.rng.words[i] = f.rng_words(i);
  fs.particles = Eigen::Map<const Eigen::MatrixXd>(f.particles().data(),
                                                   f.rows(), f.cols());
  fs.weights = Eigen::Map<const Eigen::VectorXd>(f.weights().data(), f.cols());
  if (f.next_particles() < 0 || f.next_particles() > 100000)
    return absl::DataLossError("snapshot: next particle count out of range");
  fs.next_particles = f.next_particles();
  // The filter keeps only the points that fit its window (SilhouetteTravel::
  // Restore), so a long list costs nothing beyond reading it.
  if (f.travel_floor_mm_size() != 2 * f.travel_frames_size())
    return absl::DataLossError("snapshot: travel points do not agree");
  fs.observed_travel.clock = f.travel_clock();
  for (int i = 0; i < f.travel_frames_size(); ++i) {
    fs.observed_travel.points.push_back(
        {f.travel_frames(i), Eigen::Vector2d(f.travel_floor_mm(2 * i),
                                             f.travel_floor_mm(2 * i + 1))});
  }
  return state;
}

}  // namespace posestream::server
