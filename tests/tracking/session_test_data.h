// The small generated dataset as a tracking session receives it: C1's video
// as JPEG, its empty scene on the evidence grid, a model of the training walk
// and a config that starts from the truth.
#ifndef POSESTREAM_TESTS_TRACKING_SESSION_TEST_DATA_H_
#define POSESTREAM_TESTS_TRACKING_SESSION_TEST_DATA_H_

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/formats/humaneva.h"
#include "core/formats/jpeg_decoder.h"
#include "core/formats/pose_csv.h"
#include "core/tracking/motion_model.h"
#include "core/tracking/tracking_session.h"

namespace posestream::core {

inline const std::string kDataset = POSESTREAM_TEST_DATASET;

// The test dataset's C1 video as the server receives it (JPEG), a model of
// its training motion, and a session config that starts from the truth.
struct Fixture {
  SessionConfig config;
  std::vector<std::string> jpeg;
  std::vector<cv::Mat> background;  // on the evidence grid
  std::vector<cv::Mat> frames;      // BGR
  std::vector<std::string> empty_scene_jpeg;  // the background video, JPEG
};

inline std::string Jpeg(const cv::Mat& image) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
  return std::string(buf.begin(), buf.end());
}

inline const Fixture& Data() {
  static const Fixture* data = [] {
    auto* f = new Fixture;
    const TrialData trial =
        *ReadTrial(kDataset, TrialId{"S1", "Walking", 1, "C1"});
    f->config.camera = trial.calibration;
    f->config.model = *TrainMotionModel(
        {*ReadPoseCsv(MotionPath(kDataset, "S1", "Walking", 3))});
    f->config.filter.num_particles = 60;
    f->config.filter.seed = 3;
    f->config.initial_pose = trial.ground_truth->poses.front();
    f->frames = *ReadVideoFrames(trial.video_path, 30);
    for (const cv::Mat& m : f->frames) f->jpeg.push_back(Jpeg(m));
    JpegDecoder decoder(f->config.jpeg);
    const std::vector<cv::Mat> empty_scene =
        *ReadVideoFrames(trial.background_path, 20);
    for (const cv::Mat& b : empty_scene) {
      f->empty_scene_jpeg.push_back(Jpeg(b));
      f->background.push_back(*decoder.Decode(f->empty_scene_jpeg.back(), {},
                                              f->config.evidence.reduction));
    }
    return f;
  }();
  return *data;
}

}  // namespace posestream::core

#endif  // POSESTREAM_TESTS_TRACKING_SESSION_TEST_DATA_H_
