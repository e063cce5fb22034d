#include "core/formats/pose_csv.h"

#include <gtest/gtest.h>

#include <string>

#include "core/support/random.h"

namespace posestream::core {
namespace {

PoseSequence RandomSequenceWithGaps() {
  Rng rng(11);
  PoseSequence seq;
  for (int64_t f : {0, 1, 2, 5, 6, 40, 41, 1000}) {
    Joints j;
    for (int c = 0; c < kNumJoints; ++c) {
      j.col(c) =
          Eigen::Vector3d(rng.Uniform(-3000, 3000), rng.Uniform(-3000, 3000),
                          rng.Uniform(0, 1800));
    }
    seq.Append(f, j);
  }
  return seq;
}

TEST(PoseCsvTest, HeaderNamesEveryJoint) {
  const std::string h = PoseCsvHeader();
  EXPECT_EQ(h.rfind("frame,pelvis_x,pelvis_y,pelvis_z,thorax_x,", 0), 0u);
  EXPECT_TRUE(h.ends_with(",head_x,head_y,head_z"));
  EXPECT_EQ(std::count(h.begin(), h.end(), ','), 45);
}

TEST(PoseCsvTest, GapsRoundTripBitExactly) {
  const PoseSequence seq = RandomSequenceWithGaps();
  const std::string path = testing::TempDir() + "/gaps.csv";
  ASSERT_TRUE(WritePoseCsv(path, seq).ok());
  absl::StatusOr<PoseSequence> back = ReadPoseCsv(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->frames, seq.frames);
  ASSERT_EQ(back->size(), seq.size());
  for (std::size_t i = 0; i < seq.size(); ++i)
    EXPECT_TRUE(back->poses[i] == seq.poses[i]);
  EXPECT_NE(back->Find(40), nullptr);
  EXPECT_EQ(back->Find(3), nullptr);
  EXPECT_EQ(back->Find(2000), nullptr);
}

TEST(PoseCsvTest, RefusesMalformedFilesWithTheLine) {
  const std::string good = FormatPoseCsv(RandomSequenceWithGaps());
  const std::string header = PoseCsvHeader() + "\n";
  const std::string row = good.substr(
      header.size(), good.find('\n', header.size()) - header.size());

  auto message = [](const std::string& text) {
    absl::StatusOr<PoseSequence> r = ParsePoseCsv(text);
    EXPECT_FALSE(r.ok());
    return std::string(r.status().message());
  };
  EXPECT_NE(message("").find("header"), std::string::npos);
  EXPECT_NE(message("frame,a,b\n").find("header"), std::string::npos);
  EXPECT_NE(message(header + "0,1,2\n").find("line 2: expected 46 fields"),
            std::string::npos);
  EXPECT_NE(message(header + row + "\n" + row + "\n")
                .find("line 3: frame 0 does not follow"),
            std::string::npos);
  std::string nan_row = row;
  nan_row.replace(nan_row.find(',') + 1, 0, "nan");
  EXPECT_NE(message(header + nan_row + "\n").find("not a finite number"),
            std::string::npos);
  std::string neg = row;
  neg.replace(0, 1, "-1");
  EXPECT_NE(message(header + neg + "\n").find("non-negative integer"),
            std::string::npos);
  // Windows line ends and a trailing empty line are fine.
  std::string crlf =
      header.substr(0, header.size() - 1) + "\r\n" + row + "\r\n\n";
  EXPECT_TRUE(ParsePoseCsv(crlf).ok());
}

TEST(PoseCsvTest, RefusesOversizedFiles) {
  const std::string path = testing::TempDir() + "/big.csv";
  ASSERT_TRUE(WritePoseCsv(path, RandomSequenceWithGaps()).ok());
  PoseCsvOptions small;
  small.max_bytes = 100;
  const absl::Status s = ReadPoseCsv(path, small).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("limit"), std::string::npos);
}

TEST(PoseCsvTest, ProjectionCsvLeavesInvisibleJointsEmpty) {
  Joints2d px = Joints2d::Constant(1.5);
  std::array<bool, kNumJoints> valid;
  valid.fill(true);
  valid[kHead] = false;
  const std::string csv = FormatProjectionCsv({7}, {px}, {valid});
  EXPECT_EQ(csv.rfind("frame,pelvis_u,pelvis_v,", 0), 0u);
  EXPECT_TRUE(csv.ends_with("1.5,1.5,,\n")) << csv;
}

}  // namespace
}  // namespace posestream::core
