// Camera-like frames into one live tracking session, so that most inputs get
// past the JPEG header to the evidence, the criteria and the filter
// (fuzz_session_frames, whose bytes are the JPEG, mostly stops at the header).
// Here the fuzzer's bytes say how to make each frame: which frame of a
// rendered walk, what to paint over it, the encoder's quality, and at most
// one edit of the encoded result (a scan-data byte, a truncation, a marker in
// the scan, a size field): real headers, mutated scan data and sizes.
// Input: records of kRecordBytes (a short tail is ignored), at most
// kMaxRecords per input:
//   [0] walk frame   [1] index step   [2] JPEG quality   [3] paint
//   [4..7] paint x, y, w, h (or shift)   [8] edit   [9..10] edit position
//   [11] edit value
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/concurrency/library_threads.h"
#include "core/synth/synth.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"
#include "core/tracking/tracking_session.h"
#include "tests/fuzz/fuzz_stats.h"

namespace {

using namespace posestream::core;

constexpr std::size_t kRecordBytes = 12;
constexpr std::size_t kMaxRecords = 4;  // frames per input

struct World {
  std::unique_ptr<TrackingSession> session;
  std::unique_ptr<SceneRenderer> renderer;
  SynthBody body = SynthBody::ForHeight(1750);
  SynthAppearance look = SynthAppearance::FromSeed(5);
  std::vector<WalkFrame> walk;
  std::vector<cv::Mat> rendered;  // per walk frame, rendered on first use
  cv::Mat background;
};

// The camera at a quarter of its 640x480 (160x120): frames, renders and
// evidence have 1/16 of the pixels. The person stays 70 px tall, over min_area
// and on a render grid of 40x30; the px options scale with it. Distortion is in
// normalised coordinates, so it stays.
constexpr double kScale = 0.25;

World& TheWorld() {
  static World* w = [] {
    RunLibrariesOnCallerThreads();  // as the server and the CLI run them
    auto* w = new World;
    SessionConfig c;
    c.camera = Camera::Create(*SynthCalibration("C1", 1))
                   ->Scaled(kScale)
                   .calibration();
    c.evidence.dilation_px = 2;
    c.evidence.tau_px = 4;
    c.evidence.roi_margin_px = 6;
    c.evidence.background.min_area = 200 * kScale * kScale;
    c.evidence.background.close_size = 3;
    // The filter's work is renders, slow under ASan and coverage, so every
    // count is cut to what still takes each path: a loss re-seeds from a
    // silhouette search of reseed_samples x reseed_headings x 5 depths renders
    // (800 by default, most of a LOST frame's time; 20 here), a frame whose
    // particles fail the criteria draws again up to max_extra_rounds times.
    c.filter.reseed_samples = 2;
    c.filter.reseed_headings = 2;
    c.filter.max_extra_rounds = 2;
    WalkOptions walk;
    walk.frames = 120;
    w->walk = *GenerateWalk(walk, w->body);
    PoseSequence seq;
    for (std::size_t f = 0; f < w->walk.size(); ++f)
      seq.Append(f, w->walk[f].joints);
    c.model = *TrainMotionModel({seq});
    c.filter.num_particles = 8;
    c.initial_pose = w->walk[0].joints;
    w->renderer = std::make_unique<SceneRenderer>(*Camera::Create(c.camera), 7);
    SynthRng rng(3);
    std::vector<cv::Mat> background;
    for (int i = 0; i < 3; ++i)
      background.push_back(w->renderer->RenderEmpty(rng));
    w->background = background[0];
    w->rendered.resize(w->walk.size());
    w->session = std::move(*TrackingSession::Create(c, background));
    return w;
  }();
  return *w;
}

const cv::Mat& WalkImage(World& w, std::size_t frame) {
  cv::Mat& image = w.rendered[frame];
  if (image.empty()) {
    SynthRng rng(100 + frame);
    image = w.renderer->RenderPerson(w.walk[frame], w.body, w.look, rng);
  }
  return image;
}

// With POSESTREAM_FUZZ_STATS set, how deep the frames got, printed at exit: a
// check that a faster target still reaches the filter and re-acquisition.
struct Stats {
  long frames = 0, tracked = 0, person = 0, fallback = 0, lost = 0,
       reacquired = 0;
};
void PrintStats(const Stats& t) {
  std::fprintf(stderr,
               "fuzz_tracked_frames stats: %ld frames, %ld tracked, %ld "
               "with a person, %ld criteria fallback, %ld answered LOST, "
               "%ld re-acquired\n",
               t.frames, t.tracked, t.person, t.fallback, t.lost, t.reacquired);
}
Stats& TheStats() { return posestream::fuzz::FuzzStats<Stats, PrintStats>(); }

// What the record's paint byte asks for, drawn over `image`.
void Paint(const uint8_t* r, const World& w, cv::Mat* image) {
  const cv::Rect box(r[4] * image->cols / 256, r[5] * image->rows / 256,
                     1 + r[6] * image->cols / 256,
                     1 + r[7] * image->rows / 256);
  const cv::Rect roi = box & cv::Rect(0, 0, image->cols, image->rows);
  switch (r[3] % 7) {
    case 0:
      break;
    case 1:  // an occluder of one colour
      (*image)(roi).setTo(cv::Scalar(r[7], r[6], r[5]));
      break;
    case 2:  // the person gone
      w.background.copyTo(*image);
      break;
    case 3: {  // the camera knocked: the whole frame shifted
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, int{r[4]} - 128, 0,
                             1, int{r[5]} - 128);
      cv::warpAffine(image->clone(), *image, shift, image->size());
      break;
    }
    case 4:  // a burst of noise
      cv::randu((*image)(roi), cv::Scalar::all(0), cv::Scalar::all(256));
      break;
    case 5:  // a lighting change
      *image = *image * (0.25 + r[6] / 128.0);
      break;
    default:  // a flat frame
      image->setTo(cv::Scalar::all(r[7]));
  }
}

std::string Encode(const cv::Mat& image, int quality) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", image, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return std::string(buf.begin(), buf.end());
}

// Where the entropy-coded scan starts (after the SOS segment), or npos.
std::size_t ScanStart(const std::string& jpeg) {
  const std::size_t sos = jpeg.find("\xff\xda");
  if (sos == std::string::npos || sos + 4 > jpeg.size()) return sos;
  const std::size_t length = (static_cast<uint8_t>(jpeg[sos + 2]) << 8) |
                             static_cast<uint8_t>(jpeg[sos + 3]);
  return std::min(jpeg.size(), sos + 2 + length);
}

// At most one edit of the encoded frame.
void Edit(const uint8_t* r, std::string* jpeg) {
  const std::size_t scan = ScanStart(*jpeg);
  if (scan == std::string::npos || scan + 2 >= jpeg->size()) return;
  const std::size_t scan_bytes = jpeg->size() - 2 - scan;  // less EOI
  const std::size_t at = scan + ((r[9] << 8) | r[10]) % scan_bytes;
  switch (r[8] % 8) {
    case 4:  // one scan byte changed
      (*jpeg)[at] = static_cast<char>((*jpeg)[at] ^ (r[11] | 1));
      break;
    case 5:  // the frame cut short
      jpeg->resize(at);
      break;
    case 6:  // a marker in the middle of the scan
      jpeg->insert(at, std::string{'\xff', static_cast<char>(r[11])});
      break;
    case 7: {  // the frame's size in SOF0 changed
      const std::size_t sof = jpeg->find("\xff\xc0");
      if (sof == std::string::npos || sof + 9 > jpeg->size()) return;
      const std::size_t field = sof + ((r[11] & 1) ? 5 : 7);  // height, width
      (*jpeg)[field + 1] = static_cast<char>((*jpeg)[field + 1] + (r[11] >> 1));
      break;
    }
    default:  // half of the frames are left as encoded
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  World& w = TheWorld();
  for (std::size_t k = 0; k < kMaxRecords && (k + 1) * kRecordBytes <= size;
       ++k) {
    const uint8_t* r = data + k * kRecordBytes;
    cv::Mat image = WalkImage(w, r[0] % w.walk.size()).clone();
    Paint(r, w, &image);
    std::string jpeg = Encode(image, 5 + r[2] % 96);
    Edit(r, &jpeg);
    // Mostly the next frame; a gap of 1-2, or the same index again (refused
    // unless it is the last frame's exact bytes).
    const int step = r[1] % 8 == 0 ? 0 : 1 + r[1] % 3;
    const auto r2 =
        w.session->ProcessJpeg(w.session->last_frame_index() + step, jpeg);
    Stats& st = TheStats();
    ++st.frames;
    if (!r2.ok()) continue;
    ++st.tracked;
    st.person += w.session->last_evidence().has_person;
    st.fallback += r2->estimate.criteria_fallback;
    st.lost += r2->quality.state == TrackState::kLost;
    st.reacquired += r2->quality.reacquired;
  }
  return 0;
}
