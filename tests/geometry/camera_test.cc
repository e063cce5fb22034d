#include "core/geometry/camera.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace posestream::core {
namespace {

const std::string kCamDir =
    std::string(POSESTREAM_TEST_DATA_DIR) + "/humaneva_camera";

Calibration RealCalibration() {
  absl::StatusOr<Calibration> cal = ReadCalFile(kCamDir + "/S1_C1.cal");
  if (!cal.ok() && !std::filesystem::exists(kCamDir)) {
    ADD_FAILURE() << "test data missing at " << kCamDir;
  }
  EXPECT_TRUE(cal.ok()) << cal.status();
  return cal.value_or(Calibration{});
}

TEST(CameraTest, MatchesHumanEvaProjectionVectors) {
  const Calibration cal = RealCalibration();
  absl::StatusOr<Camera> camera = Camera::Create(cal);
  ASSERT_TRUE(camera.ok()) << camera.status();
  std::ifstream in(kCamDir + "/S1_C1_projection_vectors.csv");
  ASSERT_TRUE(in);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x_mm,y_mm,z_mm,u_px,v_px,depth_mm");
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
    ASSERT_EQ(v.size(), 6u) << line;
    const Eigen::Vector3d world(v[0], v[1], v[2]);
    const auto px = camera->Project(world);
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR(px->x(), v[3], 1e-4) << line;
    EXPECT_NEAR(px->y(), v[4], 1e-4) << line;
    EXPECT_NEAR(camera->Depth(world), v[5], 1e-4) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 16);
}

TEST(CameraTest, JacobianMatchesFiniteDifferences) {
  // The real calibration's distortion and skew, at points across the image.
  const Camera camera = *Camera::Create(RealCalibration());
  for (const Eigen::Vector3d& cam :
       {Eigen::Vector3d(0, 0, 4000), Eigen::Vector3d(-1500, 900, 3500),
        Eigen::Vector3d(1800, -1200, 3000), Eigen::Vector3d(300, 1100, 6000)}) {
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3> jacobian;
    ASSERT_TRUE(camera.ProjectCameraPointWithJacobian(cam, &pixel, &jacobian));
    Eigen::Vector2d plain;
    ASSERT_TRUE(camera.ProjectCameraPoint(cam, &plain));
    EXPECT_EQ(pixel, plain);
    constexpr double kStep = 1e-3;  // mm
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step[k] = kStep;
      Eigen::Vector2d ahead, behind;
      ASSERT_TRUE(camera.ProjectCameraPoint(cam + step, &ahead));
      ASSERT_TRUE(camera.ProjectCameraPoint(cam - step, &behind));
      const Eigen::Vector2d numeric = (ahead - behind) / (2 * kStep);
      EXPECT_NEAR(jacobian(0, k), numeric.x(), 1e-6) << cam.transpose();
      EXPECT_NEAR(jacobian(1, k), numeric.y(), 1e-6) << cam.transpose();
    }
  }
  Eigen::Vector2d pixel;
  Eigen::Matrix<double, 2, 3> jacobian;
  EXPECT_FALSE(
      camera.ProjectCameraPointWithJacobian({0, 0, -10}, &pixel, &jacobian));
}

TEST(CameraTest, CalWriteReadRoundTripsExactly) {
  const Calibration cal = RealCalibration();
  const std::string path = testing::TempDir() + "/roundtrip.cal";
  ASSERT_TRUE(WriteCalFile(path, cal).ok());
  absl::StatusOr<Calibration> back = ReadCalFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == cal);
  // And an awkward value that needs all 17 digits.
  Calibration odd = cal;
  odd.fx = 765.12345678901234;
  odd.translation.x() = -0.1 - 1e-16;
  ASSERT_TRUE(WriteCalFile(path, odd).ok());
  back = ReadCalFile(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->fx, odd.fx);
  EXPECT_EQ(back->translation.x(), odd.translation.x());
}

TEST(CameraTest, RefusesMalformedCal) {
  const std::string good = FormatCal(RealCalibration());
  EXPECT_FALSE(ParseCal("").ok());
  EXPECT_FALSE(ParseCal("1 2 3").ok());
  EXPECT_FALSE(ParseCal(good + " 1").ok());
  std::string bad_number = good;
  bad_number.replace(0, 3, "abc");
  const absl::Status s = ParseCal(bad_number).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("not a number"), std::string::npos) << s;
  // A matrix that is not a rotation.
  Calibration scaled = RealCalibration();
  scaled.rotation *= 2;
  EXPECT_FALSE(ParseCal(FormatCal(scaled)).ok());
  Calibration no_focal = RealCalibration();
  no_focal.fx = 0;
  EXPECT_FALSE(ParseCal(FormatCal(no_focal)).ok());
  EXPECT_EQ(ReadCalFile("/nonexistent/x.cal").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(CameraTest, RayInvertsProjectionAndMeetsTheGround) {
  const Calibration cal = RealCalibration();
  absl::StatusOr<Camera> camera = Camera::Create(cal);
  ASSERT_TRUE(camera.ok());
  for (double u = 20; u < 640; u += 75) {
    for (double v = 20; v < 480; v += 55) {
      const Eigen::Vector2d px(u, v);
      const Eigen::Vector3d ray = camera->PixelToCameraRay(px);
      Eigen::Vector2d back;
      ASSERT_TRUE(camera->ProjectCameraPoint(3000 * ray, &back));
      EXPECT_NEAR((back - px).norm(), 0, 1e-6) << u << "," << v;
      const auto ground = camera->IntersectGround(px, 0.0);
      if (ground) {
        EXPECT_NEAR(ground->z(), 0, 1e-6);
        const auto reprojected = camera->Project(*ground);
        ASSERT_TRUE(reprojected);
        EXPECT_NEAR((*reprojected - px).norm(), 0, 1e-6);
      }
    }
  }
  // The lower image rows of HumanEva's C1 look at the floor.
  EXPECT_TRUE(camera->IntersectGround({320, 470}).has_value());
}

TEST(CameraTest, ScaledCameraShrinksPixels) {
  const Calibration cal = RealCalibration();
  absl::StatusOr<Camera> camera = Camera::Create(cal);
  ASSERT_TRUE(camera.ok());
  const Camera quarter = camera->Scaled(0.25);
  EXPECT_EQ(quarter.width(), 160);
  EXPECT_EQ(quarter.height(), 120);
  const Eigen::Vector3d p(661.6, 293.2, 1245.7);
  const Eigen::Vector2d full = *camera->Project(p), small = *quarter.Project(p);
  EXPECT_NEAR(small.x(), 0.25 * (full.x() + 0.5) - 0.5, 1e-9);
  EXPECT_NEAR(small.y(), 0.25 * (full.y() + 0.5) - 0.5, 1e-9);
}

TEST(CameraTest, BehindTheCameraDoesNotProject) {
  const Calibration cal = RealCalibration();
  absl::StatusOr<Camera> camera = Camera::Create(cal);
  ASSERT_TRUE(camera.ok());
  const Eigen::Vector3d behind =
      camera->centre() - 1000 * cal.rotation.row(2).transpose();
  EXPECT_FALSE(camera->Project(behind).has_value());
}

}  // namespace
}  // namespace posestream::core
