#include "core/synth/synth_hard.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "absl/strings/str_split.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/synth/synth.h"
#include "core/synth/synth_cmu_walk.h"
#include "core/synth/synth_motion.h"
#include "core/tracking/motion_model.h"

namespace posestream::core {
namespace {

const std::string kCmu =
    std::string(POSESTREAM_TEST_DATA_DIR) + "/cmu_mocap_35";

PoseSequence Sequence(const std::vector<WalkFrame>& walk) {
  PoseSequence seq;
  for (std::size_t f = 0; f < walk.size(); ++f)
    seq.Append(static_cast<int64_t>(f), walk[f].joints);
  return seq;
}

int ComponentsFor95(const std::vector<WalkFrame>& walk) {
  absl::StatusOr<MotionModel> model = TrainMotionModel({Sequence(walk)});
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? model->dims() : 0;
}

// The hard suite's varied walk, as GenerateHardDataset makes it.
WalkOptions Varied(uint64_t seed, int frames) {
  return HardSuiteWalk(HardSuiteOptions{}, seed, frames);
}

TEST(SynthHardTest, VariedWalkNeedsAtLeastSixComponents) {
  // The standard walk, for contrast, needs 3.
  WalkOptions standard;
  standard.frames = 1500;
  const SynthBody body = SynthBody::ForHeight(1750);
  EXPECT_LE(ComponentsFor95(*GenerateWalk(standard, body)), 4);
  for (uint64_t seed : {1, 2, 3}) {
    const int d = ComponentsFor95(*GenerateWalk(Varied(seed, 1500), body));
    std::printf("varied walk, seed %d: %d components for 95 %%\n",
                static_cast<int>(seed), d);
    EXPECT_GE(d, 6) << "seed " << seed;
  }
}

TEST(SynthHardTest, VariedWalkWandersAndStaysInTheRoom) {
  const auto walk = *GenerateWalk(Varied(5, 1500), SynthBody::ForHeight(1750));
  // Heading changes of every sign and size: the path is no ellipse.
  int left = 0, right = 0;
  for (std::size_t f = 30; f < walk.size(); f += 30) {
    const double turn =
        std::remainder(walk[f].heading - walk[f - 30].heading, 2 * M_PI);
    left += turn > 0.15;
    right += turn < -0.15;
  }
  EXPECT_GT(left, 3);
  EXPECT_GT(right, 3);
  for (const WalkFrame& f : walk) {
    EXPECT_LT(f.joints.col(kPelvis).head<2>().norm(), 2500);
    // The lower foot rests on the floor.
    EXPECT_NEAR(
        std::min({f.toe[0].z(), f.toe[1].z(), f.heel[0].z(), f.heel[1].z()}), 0,
        1e-6);
  }
}

TEST(SynthHardTest, CmuWalkIsInOurWorldFrame) {
  CmuWalkOptions o;
  o.asf_path = kCmu + "/35.asf";
  o.amc_path = kCmu + "/35_01.amc";
  o.heading = 0.5;
  absl::StatusOr<CmuWalk> walk = LoadCmuWalk(o);
  ASSERT_TRUE(walk.ok()) << walk.status();
  EXPECT_EQ(walk->frames.size(), 179u);  // 358 frames at 120 Hz -> 60 Hz
  EXPECT_GT(walk->body.height, 1600);
  EXPECT_LT(walk->body.height, 1900);
  for (const WalkFrame& f : walk->frames) {
    const double head = f.joints(2, kHead);
    EXPECT_GT(head, 1400);  // z up: the head is high, the ankles low
    EXPECT_LT(head, 1800);
    EXPECT_LT(std::min(f.joints(2, kLAnkle), f.joints(2, kRAnkle)), 150);
    EXPECT_GT(f.joints(2, kPelvis), 800);
    // Left is left: walking forward, the right hip is to the right.
    const Eigen::Vector3d right = f.joints.col(kRHip) - f.joints.col(kLHip);
    const Eigen::Vector2d forward(std::cos(f.heading), std::sin(f.heading));
    EXPECT_LT(forward.x() * right.y() - forward.y() * right.x(), 0);
  }
  const Eigen::Vector3d travel = walk->frames.back().joints.col(kPelvis) -
                                 walk->frames.front().joints.col(kPelvis);
  EXPECT_NEAR(std::atan2(travel.y(), travel.x()), 0.5, 1e-6);
  const int d = ComponentsFor95(walk->frames);
  std::printf("CMU 35_01: %d components for 95 %%\n", d);
  EXPECT_GE(d, 2);
}

std::vector<std::vector<std::string>> ReadRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) rows.push_back(absl::StrSplit(line, ','));
  return rows;
}

// A small hard suite (one camera, short videos) has every case where its
// options put it.
class SmallHardSuite : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::TempDir() + "/hard_suite");
    HardSuiteOptions o = HardSuiteOptions::ForFrames(150);
    o.out_dir = *dir_;
    o.seed = 3;
    o.train_frames = 20;
    o.background_frames = 2;
    o.cameras = {"C2"};
    o.training_videos = false;
    o.cuts.lengths = {60, 40};
    o.exit.start_fraction = 0.45;
    o.exit.beyond = 600;
    o.exit.turn_radius = 400;
    o.cmu_asf = kCmu + "/35.asf";
    o.cmu_amc = kCmu + "/35_01.amc";
    options_ = new HardSuiteOptions(o);
    status_ = new absl::Status(GenerateHardDataset(o));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete options_;
    delete status_;
  }
  static std::string Path(const std::string& rel) { return *dir_ + "/" + rel; }
  static std::string* dir_;
  static HardSuiteOptions* options_;
  static absl::Status* status_;
};
std::string* SmallHardSuite::dir_ = nullptr;
HardSuiteOptions* SmallHardSuite::options_ = nullptr;
absl::Status* SmallHardSuite::status_ = nullptr;

TEST_F(SmallHardSuite, WritesTheLayout) {
  ASSERT_TRUE(status_->ok()) << *status_;
  for (const char* rel :
       {"Background/Background_1_(C2).avi", "S1/Calibration_Data/C2.cal",
        "S1/Mocap_Data/Walking_3.csv", "S1/Image_Data/Walking_1_(C2).avi",
        "S1/Image_Data/Cuts_1_(C2).avi", "S1/Image_Data/Camouflage_1_(C2).avi",
        "S1/Image_Data/Occluder_1_(C2).avi", "S1/Image_Data/Exit_1_(C2).avi",
        "S1/Mocap_Data/Exit_1_(C2).visibility.csv",
        "S1/Sync_Data/Cuts_1_(C2).ofs", "S2/Image_Data/Walking_1_(C2).avi",
        "S2/Mocap_Data/Walking_1_(C2).csv", "S2/Mocap_Data/Walking_3.csv",
        "S2/Calibration_Data/C2.cal", "synth.json"}) {
    EXPECT_TRUE(std::filesystem::exists(Path(rel))) << rel;
  }
  // The reader finds the trials (the tracker's way in).
  absl::StatusOr<TrialData> trial =
      ReadTrial(*dir_, TrialId{"S1", "Cuts", 1, "C2"});
  ASSERT_TRUE(trial.ok()) << trial.status();
}

TEST_F(SmallHardSuite, CutsJumpBetweenConsecutiveFrames) {
  ASSERT_TRUE(status_->ok()) << *status_;
  const PoseSequence gt = *ReadPoseCsv(Path("S1/Mocap_Data/Cuts_1_(C2).csv"));
  ASSERT_EQ(gt.size(), 150u);
  const auto side = ReadRows(Path("S1/Mocap_Data/Cuts_1_(C2).visibility.csv"));
  ASSERT_EQ(side.size(), 151u);
  EXPECT_EQ(side[0], (std::vector<std::string>{"frame", "source_frame",
                                               "visible", "event"}));
  int cuts = 0;
  for (std::size_t f = 1; f < gt.size(); ++f) {
    EXPECT_EQ(gt.frames[f], gt.frames[f - 1] + 1);  // no gap in the video
    const double jump =
        (gt.poses[f].col(kPelvis) - gt.poses[f - 1].col(kPelvis)).norm();
    const bool is_cut = side[f + 1].size() == 4 && side[f + 1][3] == "cut";
    if (is_cut) {
      ++cuts;
      EXPECT_GT(jump, 500) << "frame " << f;
      EXPECT_EQ(std::stoi(side[f + 1][1]) - std::stoi(side[f][1]),
                options_->cuts.lengths[cuts - 1] + 1);
    } else {
      EXPECT_LT(jump, 60) << "frame " << f;
    }
  }
  EXPECT_EQ(cuts, 2);
}

TEST_F(SmallHardSuite, CamouflageTakesTheBackgroundsColour) {
  ASSERT_TRUE(status_->ok()) << *status_;
  const CamouflageCase& c = options_->camouflage;
  std::vector<cv::Mat> frames =
      *ReadVideoFrames(Path("S1/Image_Data/Camouflage_1_(C2).avi"), 1000);
  cv::Mat background =
      ReadVideoFrames(Path("Background/Background_1_(C2).avi"), 10)->front();
  const PoseSequence gt =
      *ReadPoseCsv(Path("S1/Mocap_Data/Camouflage_1_(C2).csv"));
  const Camera camera =
      *Camera::Create(*ReadCalFile(Path("S1/Calibration_Data/C2.cal")));
  // Mean colour distance to the empty scene at the middle of the thighs:
  // large in ordinary clothes, small in camouflage.
  auto thigh_difference = [&](int f) {
    double sum = 0;
    int n = 0;
    for (int side : {0, 1}) {
      const Eigen::Vector3d hip = gt.poses[f].col(side ? kRHip : kLHip),
                            knee = gt.poses[f].col(side ? kRKnee : kLKnee);
      const auto px = camera.Project(0.5 * (hip + knee));
      if (!px) continue;
      const cv::Point p(static_cast<int>(px->x()), static_cast<int>(px->y()));
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const cv::Vec3b a = frames[f].at<cv::Vec3b>(p.y + dy, p.x + dx),
                          b = background.at<cv::Vec3b>(p.y + dy, p.x + dx);
          sum += cv::norm(cv::Vec3d(a[0], a[1], a[2]) -
                          cv::Vec3d(b[0], b[1], b[2]));
          ++n;
        }
      }
    }
    return sum / n;
  };
  const double before = thigh_difference(c.start - 3);
  const double during = thigh_difference(c.start + c.frames / 2);
  EXPECT_GT(before, 40);
  EXPECT_LT(during, 30);
  const auto side =
      ReadRows(Path("S1/Mocap_Data/Camouflage_1_(C2).visibility.csv"));
  EXPECT_EQ(side[c.start + 1][3], "camouflage");
  EXPECT_EQ(side[c.start][3].size(), 0u);
  EXPECT_EQ(side[c.start + 1][2], "1.0000");  // camouflage hides nothing
}

TEST_F(SmallHardSuite, OccluderAndExitReduceVisibility) {
  ASSERT_TRUE(status_->ok()) << *status_;
  const auto occ =
      ReadRows(Path("S1/Mocap_Data/Occluder_1_(C2).visibility.csv"));
  double occ_min = 1;
  for (std::size_t r = 1; r < occ.size(); ++r) {
    const double v = std::stod(occ[r][2]);
    if (occ[r][3] == "occluder") occ_min = std::min(occ_min, v);
    if (r < 3) {
      EXPECT_EQ(v, 1.0);
    }
  }
  EXPECT_LT(occ_min, 0.5);
  const auto exit = ReadRows(Path("S1/Mocap_Data/Exit_1_(C2).visibility.csv"));
  int zero = 0, partial = 0;
  for (std::size_t r = 1; r < exit.size(); ++r) {
    const double v = std::stod(exit[r][2]);
    zero += v == 0;
    partial += v > 0 && v < 1;
    if (v < 1) {
      EXPECT_EQ(exit[r][3], "exit");
    }
  }
  EXPECT_GT(zero, 5);  // fully out for a while
  EXPECT_GT(partial, 3);
  // Visible 0 means no joint projects into the picture.
  const PoseSequence gt = *ReadPoseCsv(Path("S1/Mocap_Data/Exit_1_(C2).csv"));
  const Camera camera =
      *Camera::Create(*ReadCalFile(Path("S1/Calibration_Data/C2.cal")));
  for (std::size_t r = 1; r < exit.size(); ++r) {
    if (std::stod(exit[r][2]) != 0) continue;
    for (int j = 0; j < kNumJoints; ++j) {
      const auto px = camera.Project(gt.poses[r - 1].col(j));
      EXPECT_TRUE(!px || px->x() < 0 || px->x() > 640 || px->y() < 0 ||
                  px->y() > 480);
    }
  }
}

TEST(SynthHardTest, StandardSuiteIsUnchangedByTheHardOne) {
  // FNV-1a of the files main wrote before the hard suite existed (seed 7,
  // C1, 3 + 2 + 1 frames). The video's bytes are those of Debian 12's OpenCV
  // 4.6 MJPG encoder: on another OpenCV only that line may differ.
  SynthOptions o;
  o.out_dir = testing::TempDir() + "/standard_again";
  o.seed = 7;
  o.frames = 3;
  o.train_frames = 2;
  o.background_frames = 1;
  o.cameras = {"C1"};
  o.training_videos = false;
  ASSERT_TRUE(GenerateDataset(o).ok());
  auto fnv = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    return h;
  };
  EXPECT_EQ(fnv(o.out_dir + "/S1/Mocap_Data/Walking_1_(C1).csv"),
            0x47be92a1a5f45344ull);
  EXPECT_EQ(fnv(o.out_dir + "/S1/Mocap_Data/Walking_3.csv"),
            0xa4e652fa799829d9ull);
  EXPECT_EQ(fnv(o.out_dir + "/S1/Calibration_Data/C1.cal"),
            0x9efb73b76afc6650ull);
  EXPECT_EQ(fnv(o.out_dir + "/synth.json"), 0xafdd2397d74463abull);
  EXPECT_EQ(fnv(o.out_dir + "/S1/Image_Data/Walking_1_(C1).avi"),
            0xcdd76210644bc2edull);
  EXPECT_EQ(fnv(o.out_dir + "/Background/Background_1_(C1).avi"),
            0x13c7aca3d01de69cull);
}

}  // namespace
}  // namespace posestream::core
