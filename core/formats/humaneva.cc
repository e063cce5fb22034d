#include "core/formats/humaneva.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <regex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/support/text_file.h"

namespace posestream::core {
namespace fs = std::filesystem;
namespace {

absl::Status Missing(const std::string& root, const std::string& path,
                     const char* what) {
  return absl::NotFoundError(
      absl::StrCat("dataset ", root, ": missing ", what, " ",
                   fs::path(path).lexically_relative(root).string()));
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::vector<fs::path> SortedEntries(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::string TrialId::Stem() const {
  return absl::StrCat(action, "_", trial, "_(", camera, ")");
}

std::string VideoPath(const std::string& root, const TrialId& id) {
  return (fs::path(root) / id.subject / "Image_Data" / (id.Stem() + ".avi"))
      .string();
}
std::string GroundTruthPath(const std::string& root, const TrialId& id) {
  return (fs::path(root) / id.subject / "Mocap_Data" / (id.Stem() + ".csv"))
      .string();
}
std::string SyncPath(const std::string& root, const TrialId& id) {
  return (fs::path(root) / id.subject / "Sync_Data" / (id.Stem() + ".ofs"))
      .string();
}
std::string CalibrationPath(const std::string& root, const std::string& subject,
                            const std::string& camera) {
  return (fs::path(root) / subject / "Calibration_Data" / (camera + ".cal"))
      .string();
}
std::string BackgroundVideoPath(const std::string& root,
                                const std::string& camera) {
  return (fs::path(root) / "Background" /
          absl::StrCat("Background_1_(", camera, ").avi"))
      .string();
}
std::string MotionPath(const std::string& root, const std::string& subject,
                       const std::string& action, int trial) {
  return (fs::path(root) / subject / "Mocap_Data" /
          absl::StrCat(action, "_", trial, ".csv"))
      .string();
}

absl::StatusOr<SyncOffsets> ReadSyncFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadTextFile(path, 4096);
  if (!text.ok()) return text.status();
  std::vector<double> v;
  for (absl::string_view token :
       absl::StrSplit(*text, absl::ByAnyChar(" \t\r\n"), absl::SkipEmpty())) {
    double x = 0;
    const auto [end, ec] =
        std::from_chars(token.data(), token.data() + token.size(), x);
    if (ec != std::errc() || end != token.data() + token.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": '", token.substr(0, 20), "' is not a number"));
    }
    v.push_back(x);
  }
  if (v.size() != 2 && v.size() != 3) {
    return absl::InvalidArgumentError(absl::StrCat(
        path,
        ": expected 2 or 3 numbers (image start, mocap start[, scale]), found ",
        v.size()));
  }
  SyncOffsets s{v[0], v[1], v.size() == 3 ? v[2] : 1.0};
  if (s.mocap_scale <= 0)
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": scale must be positive"));
  return s;
}

absl::StatusOr<TrialData> ReadTrial(const std::string& root, const TrialId& id,
                                    const TrialReadOptions& options) {
  TrialData data;
  data.id = id;
  data.video_path = VideoPath(root, id);
  data.background_path = BackgroundVideoPath(root, id.camera);
  const std::string cal_path = CalibrationPath(root, id.subject, id.camera);
  const std::string gt_path = GroundTruthPath(root, id);
  const std::string sync_path = SyncPath(root, id);
  if (!IsFile(data.video_path)) return Missing(root, data.video_path, "video");
  if (!IsFile(data.background_path))
    return Missing(root, data.background_path, "background video");
  if (!IsFile(cal_path)) return Missing(root, cal_path, "calibration");
  absl::StatusOr<Calibration> cal = ReadCalFile(cal_path);
  if (!cal.ok()) return cal.status();
  data.calibration = *cal;
  if (IsFile(gt_path)) {
    absl::StatusOr<PoseSequence> gt = ReadPoseCsv(gt_path, options.csv);
    if (!gt.ok()) return gt.status();
    data.ground_truth = std::move(*gt);
  } else if (options.require_ground_truth) {
    return Missing(root, gt_path, "ground truth");
  }
  if (IsFile(sync_path)) {
    absl::StatusOr<SyncOffsets> sync = ReadSyncFile(sync_path);
    if (!sync.ok()) return sync.status();
    data.sync = *sync;
  }
  return data;
}

absl::StatusOr<DatasetIndex> ScanDataset(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    return absl::NotFoundError(
        absl::StrCat("dataset ", root, ": not a directory"));
  DatasetIndex index;
  const std::regex video_re(R"(([A-Za-z]+)_(\d+)_\((C\d+)\)\.avi)");
  const std::regex motion_re(R"([A-Za-z]+_\d+\.csv)");
  const std::regex background_re(R"(Background_1_\((C\d+)\)\.avi)");
  const std::regex cal_re(R"((C\d+)\.cal)");
  for (const fs::path& p : SortedEntries(fs::path(root) / "Background")) {
    std::smatch m;
    const std::string name = p.filename().string();
    if (std::regex_match(name, m, background_re))
      index.background_cameras.push_back(m[1]);
  }
  for (const fs::path& subject_dir : SortedEntries(root)) {
    const std::string subject = subject_dir.filename().string();
    if (subject.empty() || subject[0] != 'S' ||
        !fs::is_directory(subject_dir, ec))
      continue;
    for (const fs::path& p : SortedEntries(subject_dir / "Image_Data")) {
      std::smatch m;
      const std::string name = p.filename().string();
      if (!std::regex_match(name, m, video_re)) continue;
      DatasetEntry e;
      e.id = TrialId{subject, m[1], std::stoi(m[2]), m[3]};
      e.has_ground_truth = IsFile(GroundTruthPath(root, e.id));
      e.has_sync = IsFile(SyncPath(root, e.id));
      index.videos.push_back(e);
    }
    for (const fs::path& p : SortedEntries(subject_dir / "Mocap_Data")) {
      const std::string name = p.filename().string();
      if (std::regex_match(name, motion_re)) {
        index.motion_files.push_back(
            (fs::path(subject) / "Mocap_Data" / name).string());
      }
    }
    for (const fs::path& p : SortedEntries(subject_dir / "Calibration_Data")) {
      std::smatch m;
      const std::string name = p.filename().string();
      if (std::regex_match(name, m, cal_re))
        index.calibrations.push_back(subject + "/" + m[1].str());
    }
  }
  return index;
}

absl::StatusOr<VideoReader> VideoReader::Open(const std::string& path) {
  if (!IsFile(path))
    return absl::NotFoundError(absl::StrCat(path, ": no such video"));
  VideoReader r;
  r.path_ = path;
  try {
    // FFmpeg by name: without a preference OpenCV first probes the other
    // backends, gPhoto2's USB camera autodetection among them (slow, and it
    // leaks, as LeakSanitizer found).
    r.capture_ = std::make_unique<cv::VideoCapture>(path, cv::CAP_FFMPEG);
    if (!r.capture_->isOpened()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": not a video OpenCV can read"));
    }
    r.fps_ = r.capture_->get(cv::CAP_PROP_FPS);
    r.declared_frames_ =
        static_cast<int64_t>(r.capture_->get(cv::CAP_PROP_FRAME_COUNT));
    r.size_ =
        cv::Size(static_cast<int>(r.capture_->get(cv::CAP_PROP_FRAME_WIDTH)),
                 static_cast<int>(r.capture_->get(cv::CAP_PROP_FRAME_HEIGHT)));
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": cannot open video: ", e.what()));
  }
  if (r.size_.width <= 0 || r.size_.height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": video has no frame size"));
  }
  return r;
}

bool VideoReader::Read(cv::Mat* frame) {
  try {
    if (!capture_->read(*frame) || frame->empty()) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  return frame->type() == CV_8UC3;
}

absl::StatusOr<std::vector<cv::Mat>> ReadVideoFrames(const std::string& path,
                                                     int max_frames) {
  absl::StatusOr<VideoReader> reader = VideoReader::Open(path);
  if (!reader.ok()) return reader.status();
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while ((max_frames < 0 || static_cast<int>(frames.size()) < max_frames) &&
         reader->Read(&frame)) {
    frames.push_back(frame.clone());
  }
  if (frames.empty())
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": video has no readable frame"));
  return frames;
}

}  // namespace posestream::core
