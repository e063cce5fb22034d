// Writes the seed corpora of the fuzz targets into DIR/<target>/ from
// generated data (no files needed): `make_fuzz_seeds DIR`. The seeds in the
// repository were made with it; crash reproducers are added beside them.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/formats/pose_csv.h"
#include "core/geometry/camera.h"
#include "core/synth/synth.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"
#include "core/tracking/motion_model.h"
#include "posestream/v1/tracker.pb.h"
#include "server/session_snapshot.h"

namespace {

namespace fs = std::filesystem;
using namespace posestream;

void Write(const fs::path& dir, const std::string& target,
           const std::string& name, const std::string& bytes) {
  fs::create_directories(dir / target);
  std::ofstream(dir / target / name, std::ios::binary) << bytes;
}

std::string Jpeg(const cv::Mat& image, int quality) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return std::string(buf.begin(), buf.end());
}

std::string Record(int index_offset, const std::string& jpeg) {
  std::string r;
  r.push_back(static_cast<char>(index_offset & 0xff));
  r.push_back(static_cast<char>(index_offset >> 8));
  r.push_back(static_cast<char>(jpeg.size() & 0xff));
  r.push_back(static_cast<char>(jpeg.size() >> 8));
  return r + jpeg;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  const core::Calibration cal = *core::SynthCalibration("C1", 1);
  Write(dir, "fuzz_cal", "synth_c1.cal", core::FormatCal(cal));
  const core::SynthBody body = core::SynthBody::ForHeight(1750);
  core::WalkOptions w;
  w.frames = 120;
  const std::vector<core::WalkFrame> walk = *core::GenerateWalk(w, body);
  core::PoseSequence seq;
  for (std::size_t f = 0; f < walk.size(); ++f) seq.Append(f, walk[f].joints);
  core::PoseSequence few;
  for (std::size_t f = 0; f < 4; ++f) few.Append(f * 2, walk[f].joints);
  Write(dir, "fuzz_pose_csv", "four_poses_with_gaps.csv",
        core::FormatPoseCsv(few));
  const core::MotionModel model = *core::TrainMotionModel({seq});
  Write(dir, "fuzz_motion_model", "walk.model",
        core::SerializeMotionModel(model));

  const core::Camera camera = *core::Camera::Create(cal);
  const core::SceneRenderer renderer(camera, 7);
  core::SynthRng rng(3);
  const cv::Mat person = renderer.RenderPerson(
      walk[1], body, core::SynthAppearance::FromSeed(1), rng);
  cv::Mat small;
  cv::resize(person, small, {64, 48});
  Write(dir, "fuzz_jpeg", "small.jpg", Jpeg(small, 80));
  Write(dir, "fuzz_jpeg", "grey.jpg", [&] {
    cv::Mat g;
    cv::cvtColor(small, g, cv::COLOR_BGR2GRAY);
    return Jpeg(g, 50);
  }());
  const std::string frame = Jpeg(person, 40);
  Write(dir, "fuzz_session_frames", "two_frames.bin",
        Record(2, frame) + Record(3, frame));
  Write(dir, "fuzz_session_frames", "frame_then_bad.bin",
        Record(2, frame) + Record(3, frame.substr(0, frame.size() / 3)) +
            Record(1, frame));

  // fuzz_tracked_frames: 12-byte records that say how to make each frame
  // (see its header): the walk in order, then one of each paint and edit.
  std::string walk_in_order, every_change;
  for (int f = 1; f <= 4; ++f)
    walk_in_order +=
        std::string{static_cast<char>(f), 1, 80, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int k = 1; k <= 4; ++k) {
    const char walk = static_cast<char>(4 + k), paint = static_cast<char>(k),
               edit = static_cast<char>(3 + k);
    const char record[] = {walk, 1, 60, paint, 64, 64, 32, 48, edit, 1, 32, 5};
    every_change.append(record, sizeof(record));
  }
  Write(dir, "fuzz_tracked_frames", "walk_in_order.bin", walk_in_order);
  Write(dir, "fuzz_tracked_frames", "every_change.bin", every_change);

  // fuzz_service_messages: [call][length: 2 bytes][payload] records (see its
  // header). A session created, tracked, read and closed; then calls that are
  // refused: too many particles, a frame that is not a JPEG, an unknown
  // session.
  const auto call = [](int call, const std::string& payload) {
    return std::string{static_cast<char>(call),
                       static_cast<char>(payload.size() & 0xff),
                       static_cast<char>(payload.size() >> 8)} +
           payload;
  };
  Write(dir, "fuzz_service_messages", "create_track_close.bin",
        call(0, "") + call(1, std::string(3, '\0')) + call(2, "f0") +
            call(3, "f0"));
  v1::CreateSessionRequest too_many;
  too_many.mutable_tracker()->set_num_particles(100000);
  v1::Frame not_jpeg;
  not_jpeg.set_jpeg("not a JPEG");
  const std::string bad_frame = not_jpeg.SerializeAsString();
  Write(dir, "fuzz_service_messages", "refusals.bin",
        call(4, too_many.SerializeAsString()) + call(0, "") +
            call(1, std::string(1, static_cast<char>(bad_frame.size())) +
                        bad_frame + std::string(1, '\0')) +
            call(5, std::string(1, '\0')));

  snapshot::v1::SessionSnapshot s;
  s.set_session_id("seed");
  core::SessionState state;
  state.filter.particles = Eigen::MatrixXd::Ones(8 + 2 * model.dims(), 3);
  state.filter.weights = Eigen::VectorXd::Constant(3, 1.0 / 3);
  server::FillSnapshotState(state, &s);
  Write(dir, "fuzz_snapshot", "small.snapshot", server::EncodeSnapshotFile(s));
  std::printf("seed corpora written to %s\n", dir.c_str());
  return 0;
}
