// Per-stage costs of tracking one 640x480 frame, on a scene the generator
// renders in-process (no files needed).
#include <benchmark/benchmark.h>

#include <map>

#include <opencv2/imgcodecs.hpp>

#include "core/concurrency/library_threads.h"
#include "core/evidence/image_evidence.h"
#include "core/formats/jpeg_decoder.h"
#include "core/synth/synth.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_scene.h"
#include "core/tracking/particle_filter.h"

namespace posestream::core {
namespace {

struct Scene {
  std::optional<Camera> camera;
  MotionModel model;
  std::vector<WalkFrame> walk;
  std::vector<cv::Mat> background;
  cv::Mat frame;
  std::string jpeg;
  cv::Mat grid_frame;  // the JPEG decoded onto the evidence grid, as a session does
  std::unique_ptr<EvidenceExtractor> extractor;
  ImageEvidence evidence;
};

const Scene& TheScene() {
  static const Scene* scene = [] {
    auto* s = new Scene;
    s->camera = *Camera::Create(*SynthCalibration("C1", 1));
    const SynthBody body = SynthBody::ForHeight(1750);
    WalkOptions w;
    w.frames = 600;
    s->walk = *GenerateWalk(w, body);
    PoseSequence seq;
    for (std::size_t f = 0; f < s->walk.size(); ++f)
      seq.Append(f, s->walk[f].joints);
    s->model = *TrainMotionModel({seq});
    const SceneRenderer renderer(*s->camera, 7);
    SynthRng rng(3);
    for (int i = 0; i < 30; ++i)
      s->background.push_back(renderer.RenderEmpty(rng));
    s->frame = renderer.RenderPerson(s->walk[100], body,
                                     SynthAppearance::FromSeed(1), rng);
    std::vector<uint8_t> buf;
    cv::imencode(".jpg", s->frame, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
    s->jpeg.assign(buf.begin(), buf.end());
    s->extractor = *EvidenceExtractor::Create({}, s->background);
    s->grid_frame = *JpegDecoder({}).Decode(
        s->jpeg, {}, s->extractor->options().reduction);
    s->evidence = *s->extractor->Extract(s->grid_frame);
    return s;
  }();
  return *scene;
}

// The argument is the reduction: 1 is the whole frame, 2 what a session
// decodes (EvidenceExtractor::Options::reduction).
void BM_JpegDecode(benchmark::State& state) {
  const Scene& s = TheScene();
  JpegDecoder decoder({});
  const int reduction = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(decoder.Decode(s.jpeg, {}, reduction));
}
BENCHMARK(BM_JpegDecode)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// The frame as decoded onto the evidence grid, the whole frame searched.
void BM_EvidencePerFrame(benchmark::State& state) {
  const Scene& s = TheScene();
  for (auto _ : state)
    benchmark::DoNotOptimize(s.extractor->Extract(s.grid_frame));
}
BENCHMARK(BM_EvidencePerFrame)->Unit(benchmark::kMicrosecond);

// While tracking: the person is searched near the previous frame's silhouette.
void BM_EvidencePerFrameTracking(benchmark::State& state) {
  const Scene& s = TheScene();
  for (auto _ : state)
    benchmark::DoNotOptimize(
        s.extractor->Extract(s.grid_frame, s.evidence.bounds));
}
BENCHMARK(BM_EvidencePerFrameTracking)->Unit(benchmark::kMicrosecond);

void BM_CriteriaPerParticle(benchmark::State& state) {
  const Scene& s = TheScene();
  auto lik = *Likelihood::Create({}, *s.camera, s.model.shape,
                                 s.model.joint_bounds, 0.25);
  const Joints& pose = s.walk[100].joints;
  for (auto _ : state) {
    const bool ok = lik->PassesCriteria(pose, s.evidence, true, true);
    benchmark::DoNotOptimize(ok);
  }
}
BENCHMARK(BM_CriteriaPerParticle)->Unit(benchmark::kMicrosecond);

// The argument is the outline: 0 the hull of rings, 1 the tangents.
void BM_BottomLayerPerParticle(benchmark::State& state) {
  const Scene& s = TheScene();
  Likelihood::Options o;
  o.outline = state.range(0) == 0 ? BodyRenderer::Outline::kRings
                                  : BodyRenderer::Outline::kTangents;
  auto lik = *Likelihood::Create(o, *s.camera, s.model.shape,
                                 s.model.joint_bounds, 0.25);
  const Joints& pose = s.walk[100].joints;
  for (auto _ : state)
    benchmark::DoNotOptimize(lik->Evaluate(pose, s.evidence));
}
BENCHMARK(BM_BottomLayerPerParticle)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

// The scene's evidence with its silhouette at `percent` of the frame (the
// render scale); 25 is the scene's own. A render scale above 1/2 needs the
// evidence at full resolution.
const ImageEvidence& EvidenceAtScale(int percent) {
  static std::map<int, ImageEvidence> by_scale;
  const auto it = by_scale.find(percent);
  if (it != by_scale.end()) return it->second;
  const Scene& s = TheScene();
  EvidenceExtractor::Options o = s.extractor->options();
  if (percent / 100.0 == o.render_scale) return s.evidence;  // the scene's own
  o.render_scale = percent / 100.0;
  if (o.render_scale * o.reduction > 1) o.reduction = 1;
  const auto extractor = *EvidenceExtractor::Create(o, s.background);
  const cv::Mat frame = *JpegDecoder({}).Decode(s.jpeg, {}, o.reduction);
  return by_scale[percent] = *extractor->Extract(frame);
}

// One filter step (prediction, criteria with re-draws, bottom layer, estimate)
// for N particles (first argument), the body model rendered at the second
// argument's percent of the frame (25 is what sessions use; a larger scale
// makes an evaluation dearer, and with it what ICPF's pruning saves).
void BM_FilterStep(benchmark::State& state, Algorithm algorithm) {
  const Scene& s = TheScene();
  ParticleFilter::Options o;
  o.algorithm = algorithm;
  o.num_particles = static_cast<int>(state.range(0));
  const double render_scale = state.range(1) / 100.0;
  auto filter = *ParticleFilter::Create(o, s.model, *s.camera, render_scale);
  const ImageEvidence& evidence = EvidenceAtScale(static_cast<int>(state.range(1)));
  int64_t evaluated = 0, pruned = 0;
  for (auto _ : state) {
    // A step from the previous frame's true pose to this frame, as in tracking.
    state.PauseTiming();
    (void)filter->InitFromJoints(s.walk[99].joints);
    state.ResumeTiming();
    const Estimate e = filter->Step(evidence, 1);
    evaluated += e.particles_evaluated;
    pruned += e.particles_pruned;
  }
  state.counters["evaluated"] = benchmark::Counter(
      static_cast<double>(evaluated), benchmark::Counter::kAvgIterations);
  state.counters["pruned"] = benchmark::Counter(
      static_cast<double>(pruned), benchmark::Counter::kAvgIterations);
}
void FilterStepArguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"N", "scale_pct"});
  for (const int n : {100, 500, 2000}) b->Args({n, 25});
  for (const int scale : {50, 100}) b->Args({500, scale});
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_FilterStep, icpf, Algorithm::kIcpf)
    ->Apply(FilterStepArguments);
BENCHMARK_CAPTURE(BM_FilterStep, condensation, Algorithm::kCondensation)
    ->Apply(FilterStepArguments);

// One ICPF step of 500 particles after a gap of `steps` frames (the
// argument): every candidate, re-draws included, is predicted that many
// times. A session predicts at most SessionConfig::max_prediction_steps
// (30), whatever the frame index says.
void BM_FilterStepAfterGap(benchmark::State& state) {
  const Scene& s = TheScene();
  ParticleFilter::Options o;
  o.num_particles = 500;
  auto filter = *ParticleFilter::Create(o, s.model, *s.camera,
                                        s.extractor->options().render_scale);
  const int steps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    (void)filter->InitFromJoints(s.walk[100 - std::min(steps, 100)].joints);
    state.ResumeTiming();
    benchmark::DoNotOptimize(filter->Step(s.evidence, steps));
  }
}
BENCHMARK(BM_FilterStepAfterGap)
    ->ArgName("steps")
    ->Arg(1)
    ->Arg(30)
    ->Arg(120)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace posestream::core

int main(int argc, char** argv) {
  posestream::core::RunLibrariesOnCallerThreads();  // as the server and CLI run
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
