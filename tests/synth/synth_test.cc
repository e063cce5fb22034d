#include "core/synth/synth.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/synth/synth_motion.h"

namespace posestream::core {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SynthTest, CamerasAreLikeHumanEvas) {
  for (const char* name : {"C1", "C2", "C3"}) {
    absl::StatusOr<Calibration> cal = SynthCalibration(name, 1);
    ASSERT_TRUE(cal.ok()) << cal.status();
    EXPECT_GE(cal->fx, 700);
    EXPECT_LE(cal->fx, 770);
    EXPECT_EQ(cal->width, 640);
    EXPECT_EQ(cal->height, 480);
    EXPECT_LT(cal->distortion[0],
              -0.1);  // barrel distortion like HumanEva's lenses
    const Camera camera = *Camera::Create(*cal);
    const double distance = camera.centre().head<2>().norm();
    EXPECT_GE(distance, 4400);
    EXPECT_LE(distance, 5200);
  }
  EXPECT_FALSE(SynthCalibration("C9", 1).ok());
}

TEST(SynthTest, TheWalkStaysInEveryCamerasView) {
  WalkOptions o;
  o.frames = 1500;
  const auto walk = *GenerateWalk(o, SynthBody::ForHeight(1790));
  for (const char* name : {"C1", "C2", "C3"}) {
    const Camera camera = *Camera::Create(*SynthCalibration(name, 1));
    int outside = 0;
    for (const WalkFrame& f : walk) {
      for (int j = 0; j < kNumJoints; ++j) {
        const auto px = camera.Project(f.joints.col(j));
        if (!px || px->x() < 5 || px->y() < 5 || px->x() > 635 || px->y() > 475)
          ++outside;
      }
    }
    EXPECT_EQ(outside, 0) << name;
  }
}

TEST(SynthTest, SameSeedSameBytes) {
  const std::string a = testing::TempDir() + "/synth_a",
                    b = testing::TempDir() + "/synth_b";
  for (const std::string& dir : {a, b}) {
    SynthOptions o;
    o.out_dir = dir;
    o.seed = 21;
    o.frames = 6;
    o.train_frames = 4;
    o.background_frames = 2;
    o.cameras = {"C2"};
    ASSERT_TRUE(GenerateDataset(o).ok());
  }
  for (const char* rel :
       {"S1/Image_Data/Walking_1_(C2).avi", "S1/Mocap_Data/Walking_1_(C2).csv",
        "S1/Mocap_Data/Walking_3.csv", "S1/Calibration_Data/C2.cal",
        "Background/Background_1_(C2).avi"}) {
    const std::string x = Slurp(a + "/" + rel), y = Slurp(b + "/" + rel);
    EXPECT_FALSE(x.empty()) << rel;
    EXPECT_EQ(x, y) << rel;
  }
}

TEST(SynthTest, RefusesBadOptions) {
  SynthOptions o;
  EXPECT_FALSE(GenerateDataset(o).ok());  // no out_dir
  o.out_dir = testing::TempDir() + "/bad";
  o.cameras = {"C7"};
  EXPECT_FALSE(GenerateDataset(o).ok());
  o.cameras = {"C1"};
  o.jpeg_quality = 0;
  EXPECT_FALSE(GenerateDataset(o).ok());
}

}  // namespace
}  // namespace posestream::core
