// A sequence of Frames into one tracking session, as a stream delivers them.
// Input: records of [frame index: 2 bytes][length: 2 bytes][JPEG bytes]. The
// session is made once (generated camera, background and motion model) and
// lives across inputs, as a server's does across frames.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/concurrency/library_threads.h"
#include "core/synth/synth.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"
#include "core/tracking/tracking_session.h"

namespace {

posestream::core::TrackingSession* Session() {
  using namespace posestream::core;
  static TrackingSession* session = [] {
    RunLibrariesOnCallerThreads();  // as the server and the CLI run them
    SessionConfig c;
    c.camera = *SynthCalibration("C1", 1);
    const SynthBody body = SynthBody::ForHeight(1750);
    WalkOptions w;
    w.frames = 120;
    const std::vector<WalkFrame> walk = *GenerateWalk(w, body);
    PoseSequence seq;
    for (std::size_t f = 0; f < walk.size(); ++f) seq.Append(f, walk[f].joints);
    c.model = *TrainMotionModel({seq});
    c.filter.num_particles = 20;
    c.initial_pose = walk[0].joints;
    const Camera camera = *Camera::Create(c.camera);
    const SceneRenderer renderer(camera, 7);
    SynthRng rng(3);
    std::vector<cv::Mat> background;
    for (int i = 0; i < 3; ++i) background.push_back(renderer.RenderEmpty(rng));
    return TrackingSession::Create(c, background)->release();
  }();
  return session;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  posestream::core::TrackingSession* session = Session();
  std::size_t at = 0;
  int64_t base = session->last_frame_index() + 1;
  while (at + 4 <= size) {
    const int64_t index = base + (data[at] | (data[at + 1] << 8)) - 2;
    const std::size_t length = data[at + 2] | (data[at + 3] << 8);
    at += 4;
    const std::size_t n = std::min(length, size - at);
    (void)session->ProcessJpeg(
        index, std::string_view(reinterpret_cast<const char*>(data + at), n));
    at += n;
  }
  return 0;
}
