#include "core/formats/humaneva.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace posestream::core {
namespace {
namespace fs = std::filesystem;

const std::string kDataset = POSESTREAM_TEST_DATASET;

// A private copy of the generated dataset that a test may damage.
std::string CopyOfDataset(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::copy(kDataset, dir, fs::copy_options::recursive);
  return dir;
}

TEST(HumanEvaTest, ScanFindsEveryFileOfAGeneratedDataset) {
  absl::StatusOr<DatasetIndex> index = ScanDataset(kDataset);
  ASSERT_TRUE(index.ok()) << index.status();
  ASSERT_EQ(index->videos.size(), 6u);  // Walking_1 and Walking_3 for C1..C3
  for (const DatasetEntry& e : index->videos) {
    EXPECT_EQ(e.id.subject, "S1");
    EXPECT_EQ(e.id.action, "Walking");
    EXPECT_TRUE(e.id.trial == 1 || e.id.trial == 3);
    EXPECT_TRUE(e.has_ground_truth) << e.id.Stem();
    EXPECT_TRUE(e.has_sync) << e.id.Stem();
  }
  EXPECT_EQ(index->background_cameras,
            (std::vector<std::string>{"C1", "C2", "C3"}));
  EXPECT_EQ(index->calibrations,
            (std::vector<std::string>{"S1/C1", "S1/C2", "S1/C3"}));
  EXPECT_NE(std::find(index->motion_files.begin(), index->motion_files.end(),
                      "S1/Mocap_Data/Walking_3.csv"),
            index->motion_files.end());
}

TEST(HumanEvaTest, ReadsATrial) {
  absl::StatusOr<TrialData> trial =
      ReadTrial(kDataset, TrialId{"S1", "Walking", 1, "C2"});
  ASSERT_TRUE(trial.ok()) << trial.status();
  ASSERT_TRUE(trial->ground_truth.has_value());
  EXPECT_EQ(trial->ground_truth->size(), 150u);
  EXPECT_EQ(trial->ground_truth->frames.front(), 0);
  ASSERT_TRUE(trial->sync.has_value());
  EXPECT_EQ(trial->sync->mocap_scale, 1);
  absl::StatusOr<std::vector<cv::Mat>> frames =
      ReadVideoFrames(trial->video_path, -1);
  ASSERT_TRUE(frames.ok()) << frames.status();
  EXPECT_EQ(frames->size(), 150u);
  EXPECT_EQ(frames->front().size(), cv::Size(640, 480));
  absl::StatusOr<std::vector<cv::Mat>> background =
      ReadVideoFrames(trial->background_path, 10);
  ASSERT_TRUE(background.ok());
  EXPECT_EQ(background->size(), 10u);
  // The training motion is there too, longer and different.
  absl::StatusOr<PoseSequence> motion =
      ReadPoseCsv(MotionPath(kDataset, "S1", "Walking", 3));
  ASSERT_TRUE(motion.ok());
  EXPECT_EQ(motion->size(), 300u);
}

TEST(HumanEvaTest, NamesTheMissingFile) {
  const std::string root = CopyOfDataset("missing");
  fs::remove(CalibrationPath(root, "S1", "C1"));
  absl::Status s = ReadTrial(root, TrialId{}).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(s.message().find("missing calibration S1/Calibration_Data/C1.cal"),
            std::string::npos)
      << s;
  fs::remove(BackgroundVideoPath(root, "C2"));
  s = ReadTrial(root, TrialId{"S1", "Walking", 1, "C2"}).status();
  EXPECT_NE(s.message().find(
                "missing background video Background/Background_1_(C2).avi"),
            std::string::npos)
      << s;
  s = ReadTrial(root, TrialId{"S1", "Walking", 2, "C3"}).status();
  EXPECT_NE(s.message().find("missing video S1/Image_Data/Walking_2_(C3).avi"),
            std::string::npos)
      << s;
  fs::remove(GroundTruthPath(root, TrialId{"S1", "Walking", 1, "C3"}));
  TrialReadOptions need_truth;
  need_truth.require_ground_truth = true;
  s = ReadTrial(root, TrialId{"S1", "Walking", 1, "C3"}, need_truth).status();
  EXPECT_NE(s.message().find("missing ground truth"), std::string::npos) << s;
  EXPECT_TRUE(ReadTrial(root, TrialId{"S1", "Walking", 1, "C3"})
                  .ok());  // truth is optional by default
}

TEST(HumanEvaTest, NamesTheMalformedFile) {
  const std::string root = CopyOfDataset("malformed");
  const TrialId id{"S1", "Walking", 1, "C1"};
  {
    std::ofstream(GroundTruthPath(root, id), std::ios::app) << "12,not,a,row\n";
  }
  absl::Status s = ReadTrial(root, id).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("Walking_1_(C1).csv"), std::string::npos) << s;
  EXPECT_NE(s.message().find("line 152"), std::string::npos) << s;

  const TrialId id2{"S1", "Walking", 1, "C2"};
  { std::ofstream(SyncPath(root, id2)) << "zero one\n"; }
  s = ReadTrial(root, id2).status();
  EXPECT_NE(s.message().find(".ofs"), std::string::npos) << s;

  const TrialId id3{"S1", "Walking", 1, "C3"};
  { std::ofstream(CalibrationPath(root, "S1", "C3")) << "1 2 3\n"; }
  s = ReadTrial(root, id3).status();
  EXPECT_NE(s.message().find("C3.cal"), std::string::npos) << s;

  {
    std::ofstream(VideoPath(root, id3), std::ios::binary)
        << "this is not a video";
  }
  s = ReadVideoFrames(VideoPath(root, id3), -1).status();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Walking_1_(C3).avi"), std::string::npos) << s;
}

TEST(HumanEvaTest, SyncFileForms) {
  const std::string path = testing::TempDir() + "/x.ofs";
  { std::ofstream(path) << "6 10\n"; }
  absl::StatusOr<SyncOffsets> s = ReadSyncFile(path);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->image_start, 6);
  EXPECT_EQ(s->mocap_start, 10);
  EXPECT_EQ(s->mocap_scale, 1);
  { std::ofstream(path) << "6 10 2 4\n"; }
  EXPECT_FALSE(ReadSyncFile(path).ok());
  EXPECT_FALSE(ScanDataset("/nonexistent/dataset").ok());
}

}  // namespace
}  // namespace posestream::core
