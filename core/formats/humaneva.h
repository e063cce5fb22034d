#ifndef POSESTREAM_CORE_FORMATS_HUMANEVA_H_
#define POSESTREAM_CORE_FORMATS_HUMANEVA_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/formats/pose_csv.h"
#include "core/geometry/camera.h"

namespace posestream::core {

// One video of the HumanEva-I layout (DESIGN §3), e.g. S1 / Walking / 1 / C1.
struct TrialId {
  std::string subject = "S1";
  std::string action = "Walking";
  int trial = 1;
  std::string camera = "C1";

  // "Walking_1_(C1)", the stem of the video, sync and per-camera ground-truth
  // names.
  std::string Stem() const;
  bool operator==(const TrialId&) const = default;
};

// Paths inside a dataset root, relative names exactly as HumanEva-I has them.
std::string VideoPath(const std::string& root, const TrialId& id);
std::string GroundTruthPath(const std::string& root, const TrialId& id);
std::string SyncPath(const std::string& root, const TrialId& id);
std::string CalibrationPath(const std::string& root, const std::string& subject,
                            const std::string& camera);
std::string BackgroundVideoPath(const std::string& root,
                                const std::string& camera);
// Motion-only ground truth of a trial, e.g. S1/Mocap_Data/Walking_3.csv.
std::string MotionPath(const std::string& root, const std::string& subject,
                       const std::string& action, int trial);

// HumanEva's .ofs: the first synchronised image frame, the matching mocap frame
// and the mocap-to-image frame-rate ratio.
struct SyncOffsets {
  double image_start = 0;
  double mocap_start = 0;
  double mocap_scale = 1;
};
// Two or three numbers (image start, mocap start [, scale]).
absl::StatusOr<SyncOffsets> ReadSyncFile(const std::string& path);

// Everything that belongs to one video, read and checked.
struct TrialData {
  TrialId id;
  std::string video_path;
  std::string background_path;
  Calibration calibration;
  std::optional<PoseSequence> ground_truth;  // absent when the file is absent
  std::optional<SyncOffsets> sync;           // absent when the file is absent
};

struct TrialReadOptions {
  bool require_ground_truth = false;
  PoseCsvOptions csv;
};

// Checks that the video, background video and calibration exist, parses the
// calibration and (when present) the ground truth and sync file. Errors name
// the missing or malformed file relative to the root.
absl::StatusOr<TrialData> ReadTrial(const std::string& root, const TrialId& id,
                                    const TrialReadOptions& options = {});

// What a scan of a dataset root found: every video and motion file the layout
// names.
struct DatasetEntry {
  TrialId id;
  bool has_ground_truth = false;
  bool has_sync = false;
};
struct DatasetIndex {
  std::vector<DatasetEntry> videos;       // S*/Image_Data/*_(C*).avi
  std::vector<std::string> motion_files;  // S*/Mocap_Data/<action>_<n>.csv
  std::vector<std::string>
      background_cameras;  // Background/Background_1_(C*).avi
  std::vector<std::string>
      calibrations;  // "S1/C1" for S*/Calibration_Data/C*.cal
};
absl::StatusOr<DatasetIndex> ScanDataset(const std::string& root);

// Frames of a video file through OpenCV, as 8-bit BGR.
class VideoReader {
 public:
  static absl::StatusOr<VideoReader> Open(const std::string& path);
  VideoReader(VideoReader&&) = default;
  VideoReader& operator=(VideoReader&&) = default;

  // Next frame (BGR, CV_8UC3); false at the end of the video.
  bool Read(cv::Mat* frame);
  double fps() const { return fps_; }
  // Number of frames the container declares (may be approximate for some
  // codecs).
  int64_t declared_frames() const { return declared_frames_; }
  cv::Size size() const { return size_; }

 private:
  VideoReader() = default;
  std::unique_ptr<cv::VideoCapture> capture_;
  std::string path_;
  double fps_ = 0;
  int64_t declared_frames_ = 0;
  cv::Size size_;
};

// Reads up to max_frames frames of a video (all when max_frames < 0).
absl::StatusOr<std::vector<cv::Mat>> ReadVideoFrames(const std::string& path,
                                                     int max_frames);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_FORMATS_HUMANEVA_H_
