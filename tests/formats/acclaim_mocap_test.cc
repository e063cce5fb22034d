#include "core/formats/acclaim_mocap.h"

#include <gtest/gtest.h>

#include <string>

namespace posestream::core {
namespace {

const std::string kDir =
    std::string(POSESTREAM_TEST_DATA_DIR) + "/cmu_mocap_35";

// The smallest ASF the reader accepts, for the malformed-input cases.
constexpr char kTinyAsf[] =
    ":units\n  length 0.45\n  angle deg\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n"
    "  orientation 0 0 0\n"
    ":bonedata\n  begin\n    id 1\n    name femur\n"
    "    direction 0 -1 0\n    length 10\n    axis 0 0 0 XYZ\n"
    "    dof rx\n  end\n"
    ":hierarchy\n  begin\n    root femur\n  end\n";

TEST(AcclaimMocapTest, ReadsCmuSubject35) {
  absl::StatusOr<AsfSkeleton> skel = ReadAsfFile(kDir + "/35.asf");
  ASSERT_TRUE(skel.ok()) << skel.status();
  EXPECT_EQ(skel->bones.size(), 30u);
  EXPECT_NEAR(skel->mm_per_unit, 25.4 / 0.45, 1e-9);
  const int ltibia = *skel->BoneIndex("ltibia");
  EXPECT_EQ(skel->bones[ltibia].parent, *skel->BoneIndex("lfemur"));
  EXPECT_EQ(skel->bones[ltibia].dofs.size(), 1u);
  EXPECT_NEAR(skel->bones[ltibia].length, 7.92551, 1e-9);
  EXPECT_EQ(skel->bones[*skel->BoneIndex("lowerback")].parent, -1);
  for (std::size_t b = 0; b < skel->bones.size(); ++b) {
    if (skel->bones[b].parent >= 0) {
      EXPECT_LT(skel->bones[b].parent, static_cast<int>(b));
    }
  }

  absl::StatusOr<AmcMotion> amc = ReadAmcFile(kDir + "/35_01.amc", *skel);
  ASSERT_TRUE(amc.ok()) << amc.status();
  ASSERT_EQ(amc->frames.size(), 358u);
  EXPECT_EQ(amc->frames.front().number, 1);
  EXPECT_EQ(amc->frames.back().number, 358);
  // Frame 1's root line: "root 4.40047 17.8934 -21.0986 ...".
  EXPECT_DOUBLE_EQ(amc->frames[0].values[0][1], 17.8934);

  // A standing adult in every frame: head top 1.5-1.9 m above the lower foot
  // (a walk bends the knees a little), feet within 12 cm of the floor the
  // walk settles on, and the root moving about 3-4 m forward (Y up in ASF).
  const int head = *skel->BoneIndex("head");
  const int ltoes = *skel->BoneIndex("ltoes"),
            rtoes = *skel->BoneIndex("rtoes");
  const int lfoot = *skel->BoneIndex("lfoot"),
            rfoot = *skel->BoneIndex("rfoot");
  double floor = 1e9;
  for (const AmcFrame& f : amc->frames) {
    const AcclaimPose p = ForwardKinematics(*skel, f);
    for (int b : {ltoes, rtoes, lfoot, rfoot})
      floor = std::min(floor, p.bone_end[b].y());
  }
  for (const AmcFrame& f : amc->frames) {
    const AcclaimPose p = ForwardKinematics(*skel, f);
    const double lowest =
        std::min({p.bone_end[ltoes].y(), p.bone_end[rtoes].y(),
                  p.bone_end[lfoot].y(), p.bone_end[rfoot].y()});
    EXPECT_LT(lowest - floor, 120) << "frame " << f.number;
    const double height = p.bone_end[head].y() - floor;
    EXPECT_GT(height, 1500) << "frame " << f.number;
    EXPECT_LT(height, 1900) << "frame " << f.number;
  }
  const AcclaimPose first = ForwardKinematics(*skel, amc->frames.front());
  const AcclaimPose last = ForwardKinematics(*skel, amc->frames.back());
  const double travel = (last.root - first.root).norm();
  EXPECT_GT(travel, 3000);
  EXPECT_LT(travel, 4500);
  // The rest pose stands about 1.6 m tall (subject 35: 1.58 m head top to
  // toe).
  const AcclaimPose rest = RestPose(*skel);
  const double rest_height =
      rest.bone_end[head].y() -
      std::min(rest.bone_end[ltoes].y(), rest.bone_end[lfoot].y());
  EXPECT_GT(rest_height, 1550);
  EXPECT_LT(rest_height, 1900);
}

TEST(AcclaimMocapTest, ForwardKinematicsTurnsBonesAboutTheirAxes) {
  absl::StatusOr<AsfSkeleton> skel = ParseAsf(kTinyAsf, "tiny.asf");
  ASSERT_TRUE(skel.ok()) << skel.status();
  AmcFrame f;
  f.values = {{1, 2, 3, 0, 0, 0}, {90}};
  const AcclaimPose p = ForwardKinematics(*skel, f);
  const double unit = 25.4 / 0.45;
  EXPECT_NEAR((p.root - Eigen::Vector3d(1, 2, 3) * unit).norm(), 0, 1e-9);
  // rx 90 degrees turns (0, -1, 0) to (0, 0, -1).
  const Eigen::Vector3d expect = p.root + Eigen::Vector3d(0, 0, -10 * unit);
  EXPECT_NEAR((p.bone_end[0] - expect).norm(), 0, 1e-9);
}

TEST(AcclaimMocapTest, RefusesMalformedFilesNamingFileAndLine) {
  struct Case {
    std::string find, replace, message;
  };
  const Case cases[] = {
      {"length 10", "length ten", "bad.asf:14: bone 'femur': length"},
      {"dof rx", "dof rq", "bad.asf:16: bone 'femur': unsupported dof 'rq'"},
      {"root femur", "root tibia",
       "bad.asf:20: hierarchy: unknown bone 'tibia'"},
      {"  end\n:hierarchy", ":hierarchy", "bone block without 'end'"},
      {"axis 0 0 0 XYZ", "axis 0 0 XYZ", "bad.asf:15: bone 'femur': axis"},
      {"direction 0 -1 0", "direction 0 0 0",
       "bad.asf:13: bone 'femur': direction"},
  };
  for (const Case& c : cases) {
    std::string text = kTinyAsf;
    const std::size_t at = text.find(c.find);
    ASSERT_NE(at, std::string::npos) << c.find;
    text.replace(at, c.find.size(), c.replace);
    absl::StatusOr<AsfSkeleton> skel = ParseAsf(text, "bad.asf");
    ASSERT_FALSE(skel.ok()) << c.find;
    EXPECT_NE(skel.status().message().find(c.message), std::string::npos)
        << skel.status().message() << " / wanted: " << c.message;
  }

  const AsfSkeleton skel = *ParseAsf(kTinyAsf, "tiny.asf");
  struct AmcCase {
    std::string text, message;
  };
  const AmcCase amc_cases[] = {
      {":DEGREES\n1\nroot 0 0 0 0 0 0\nfemur 1 2\n",
       "bad.amc:4: 'femur' needs 1 values, found 2"},
      {"1\nroot 0 0 0 0 0 0\ntibia 1\n", "bad.amc:3: unknown bone 'tibia'"},
      {"1\nroot 0 0 0 0 0 0\nfemur x\n",
       "bad.amc:3: 'femur': value 1 is not a number"},
      {"2\nfemur 1\n1\nfemur 1\n", "bad.amc:3: frame 1 does not increase"},
      {"femur 1\n", "bad.amc:1: 'femur' before the first frame number"},
      {":FULLY-SPECIFIED\n", "bad.amc: no frames"},
  };
  for (const AmcCase& c : amc_cases) {
    absl::StatusOr<AmcMotion> amc = ParseAmc(c.text, "bad.amc", skel);
    ASSERT_FALSE(amc.ok()) << c.text;
    EXPECT_NE(amc.status().message().find(c.message), std::string::npos)
        << amc.status().message();
  }
  AcclaimReadOptions small;
  small.max_frames = 1;
  EXPECT_FALSE(ParseAmc("1\nfemur 1\n2\nfemur 2\n", "x.amc", skel, small).ok());
  EXPECT_FALSE(ReadAsfFile(kDir + "/missing.asf").ok());
}

}  // namespace
}  // namespace posestream::core
