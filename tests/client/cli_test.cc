// The `posestream` CLI as a user runs it: exit codes, messages and files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/geometry/camera.h"

namespace posestream::core {
namespace {

const std::string kDataset = POSESTREAM_TEST_DATASET;

struct CliRun {
  int code;
  std::string output;
};

CliRun Cli(const std::string& args) {
  const std::string cmd = std::string(POSESTREAM_CLI) + " " + args + " 2>&1";
  CliRun r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p)) r.output += buf;
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

TEST(CliTest, ProjectWritesPixelsThatMatchTheCamera) {
  const TrialId id{"S1", "Walking", 1, "C1"};
  const std::string out = testing::TempDir() + "/projected.csv";
  const CliRun r =
      Cli("project --calibration " +
          Quote(CalibrationPath(kDataset, "S1", "C1")) + " --joints " +
          Quote(GroundTruthPath(kDataset, id)) + " --out " + Quote(out));
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("frame,pelvis_u,pelvis_v,thorax_u", 0), 0u);
  std::getline(in, row);
  const Camera camera =
      *Camera::Create(*ReadCalFile(CalibrationPath(kDataset, "S1", "C1")));
  const PoseSequence truth = *ReadPoseCsv(GroundTruthPath(kDataset, id));
  const Eigen::Vector2d head = *camera.Project(truth.poses[0].col(kHead));
  std::vector<double> v;
  std::stringstream ss(row);
  std::string field;
  while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
  ASSERT_EQ(v.size(), 31u);
  EXPECT_EQ(v[0], 0);
  EXPECT_NEAR(v[1 + 2 * kHead], head.x(), 1e-9);
  EXPECT_NEAR(v[2 + 2 * kHead], head.y(), 1e-9);
  int rows = 1;
  while (std::getline(in, row)) rows += !row.empty();
  EXPECT_EQ(rows, 150);
}

TEST(CliTest, OverlayWritesPngFrames) {
  const TrialId id{"S1", "Walking", 1, "C2"};
  const std::string out = testing::TempDir() + "/overlay";
  std::filesystem::remove_all(out);
  const CliRun r =
      Cli("overlay --video " + Quote(VideoPath(kDataset, id)) +
          " --calibration " + Quote(CalibrationPath(kDataset, "S1", "C2")) +
          " --poses " + Quote(GroundTruthPath(kDataset, id)) + " --out " +
          Quote(out) + " --range 10:30 --every 10");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name :
       {"frame_000010.png", "frame_000020.png", "frame_000030.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/frame_000040.png"));
}

TEST(CliTest, BadInputGetsAClearErrorAndExitCode) {
  CliRun r = Cli("");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("commands:"), std::string::npos);
  r = Cli("fly");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown command 'fly'"), std::string::npos);
  r = Cli("project --calibration /nonexistent.cal --joints x.csv --out y.csv");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("/nonexistent.cal"), std::string::npos) << r.output;
  r = Cli("synth");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  r =
      Cli("overlay --video x.avi --calibration y.cal --poses z.csv --out d "
          "--range 5");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--range"), std::string::npos) << r.output;
}

// HumanEva-I S3's fault (the head marker on the chest in most frames) in a
// copy of the test dataset's training motion: train names the frames and
// refuses the file; --repair rebuilds the head and says how many it rebuilt.
TEST(CliTest, TrainRefusesImpossiblePosesUnlessAskedToRepair) {
  PoseSequence seq = *ReadPoseCsv(MotionPath(kDataset, "S1", "Walking", 3));
  for (std::size_t i = 0; i < seq.size(); ++i) {
    if (i % 3 == 0) continue;
    seq.poses[i].col(14) =
        0.7 * seq.poses[i].col(1) + 0.3 * seq.poses[i].col(0);  // head
  }
  const std::string csv = testing::TempDir() + "/s3_like.csv";
  ASSERT_TRUE(WritePoseCsv(csv, seq).ok());
  const std::string model = testing::TempDir() + "/s3_like.model";
  std::filesystem::remove(model);
  CliRun r =
      Cli("train --ground_truth " + Quote(csv) + " --out " + Quote(model));
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 1: head is"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--repair"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(model));

  r = Cli("train --repair --ground_truth " + Quote(csv) + " --out " +
          Quote(model));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("rebuilt"), std::string::npos) << r.output;
  // Trained from motion alone: the warning names what is missing.
  EXPECT_NE(r.output.find("no --dataset"), std::string::npos) << r.output;
  std::ifstream in(model);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("trained_from motion"), std::string::npos);
  EXPECT_NE(text.find("joints repaired"), std::string::npos);
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// `track --smoothing_lag K` answers every frame (the last K too), keyed by the
// true frame index, says the lag in metadata and in every row, and refuses a
// lag out of range as a usage error.
TEST(CliTest, TrackWithASmoothingLagAnswersEveryFrame) {
  const std::string model = testing::TempDir() + "/smoothing.model";
  CliRun r = Cli("train --ground_truth " +
                 Quote(MotionPath(kDataset, "S1", "Walking", 3)) + " --out " +
                 Quote(model));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string common =
      "track --dataset " + Quote(kDataset) + " --model " + Quote(model) +
      " --init ground_truth --particles 40 --max_frames 25 --out ";
  const std::string plain = testing::TempDir() + "/track_lag0";
  const std::string lagged = testing::TempDir() + "/track_lag3";
  r = Cli(common + Quote(plain));
  ASSERT_EQ(r.code, 0) << r.output;
  r = Cli(common + Quote(lagged) + " --smoothing_lag 3");
  ASSERT_EQ(r.code, 0) << r.output;

  const std::vector<std::string> a = Lines(plain + "/poses.csv"),
                                 b = Lines(lagged + "/poses.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10u);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // The same frames in the same order; the poses themselves move.
    EXPECT_EQ(a[i].substr(0, a[i].find(',')), b[i].substr(0, b[i].find(',')));
    differ += a[i] != b[i];
  }
  EXPECT_GT(differ, 0);
  // The last frame has nothing after it: it is the filter's answer.
  EXPECT_EQ(a.back(), b.back());

  const std::vector<std::string> rows = Lines(lagged + "/per_frame.csv");
  ASSERT_EQ(rows.size(), a.size());
  const std::vector<std::string> header = absl::StrSplit(rows[0], ',');
  const auto column =
      std::find(header.begin(), header.end(), "lag_frames") - header.begin();
  ASSERT_LT(column, static_cast<long>(header.size())) << rows[0];
  const auto lag_of = [&](std::size_t i) {
    const std::vector<std::string> cells = absl::StrSplit(rows[i], ',');
    return cells.at(column);
  };
  EXPECT_EQ(lag_of(1), "3");
  EXPECT_EQ(lag_of(rows.size() - 3), "2");
  EXPECT_EQ(lag_of(rows.size() - 1), "0");
  std::ifstream in(lagged + "/metrics.json");
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(json.find("\"smoothing_lag\": 3"), std::string::npos) << json;

  r = Cli(common + Quote(lagged) + " --smoothing_lag -1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("smoothing lag"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace posestream::core
