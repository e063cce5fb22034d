#include "core/synth/synth_hard.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/formats/humaneva.h"
#include "core/formats/pose_csv.h"
#include "core/support/text_file.h"
#include "core/synth/synth.h"
#include "core/synth/synth_cmu_walk.h"
#include "core/synth/synth_motion.h"
#include "core/synth/synth_person.h"
#include "core/synth/synth_random.h"
#include "core/synth/synth_scene.h"
#include "core/synth/synth_visibility.h"
#include "core/synth/synth_writing.h"

#ifndef POSESTREAM_CMU_MOCAP_DIR
#define POSESTREAM_CMU_MOCAP_DIR "tests/data/cmu_mocap_35"
#endif

namespace posestream::core {
namespace fs = std::filesystem;
namespace {

constexpr double kPi = std::numbers::pi;

absl::Status Invalid(const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat("synth --suite hard: ", what));
}

bool Within(int start, int length, int frames) {
  return start >= 0 && length >= 1 && start + length <= frames;
}

// One test or training video of one camera, frame by frame.
struct Shot {
  std::vector<WalkFrame> poses;     // per video frame, world mm
  std::vector<int> source_frames;   // frame of the uncut motion
  std::vector<std::string> events;  // "", cut, camouflage, occluder, exit
  std::vector<std::optional<Panel>> occluders;
  std::vector<SynthAppearance> looks;
};

Shot PlainShot(const std::vector<WalkFrame>& walk,
               const SynthAppearance& look) {
  Shot s;
  s.poses = walk;
  for (std::size_t f = 0; f < walk.size(); ++f) {
    s.source_frames.push_back(static_cast<int>(f));
    s.events.emplace_back();
    s.occluders.emplace_back();
    s.looks.push_back(look);
  }
  return s;
}

// Per camera: the mean background colour behind each piece of clothing of
// `pose`, divided by the clothing's mean shading, as BGR albedo.
struct Camouflage {
  cv::Vec3f trousers, shirt;
};
Camouflage CamouflageColours(const SceneRenderer& scene, const WalkFrame& pose,
                             const SynthBody& body) {
  const Camera& camera = scene.camera();
  const PersonSolids solids = BuildPersonSolids(pose, body);
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (int j = 0; j < kNumJoints; ++j) {
    if (const auto px = camera.Project(pose.joints.col(j))) {
      x0 = std::min(x0, px->x());
      y0 = std::min(y0, px->y());
      x1 = std::max(x1, px->x());
      y1 = std::max(y1, px->y());
    }
  }
  const Eigen::Vector3d light = Eigen::Vector3d(-0.35, -0.25, 1.0).normalized();
  cv::Vec3d sum[2] = {cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0)};
  double shade[2] = {0, 0}, count[2] = {0, 0};
  const int margin = 60;
  for (int y = std::max(0, static_cast<int>(y0) - margin);
       y < std::min(camera.height(), static_cast<int>(y1) + margin); ++y) {
    for (int x = std::max(0, static_cast<int>(x0) - margin);
         x < std::min(camera.width(), static_cast<int>(x1) + margin); ++x) {
      const Hit hit =
          IntersectPerson(solids, camera.centre(),
                          camera.PixelToWorldRay(Eigen::Vector2d(x, y)));
      const int k = hit.material == kTrousers ? 0
                    : hit.material == kShirt  ? 1
                                              : -1;
      if (k < 0) continue;
      const cv::Vec3b bg = scene.background().at<cv::Vec3b>(y, x);
      sum[k] += cv::Vec3d(bg[0], bg[1], bg[2]);
      // The renderer's shading without the fabric texture (mean 1).
      shade[k] += 0.5 + 0.45 * std::max(0.0, hit.normal.dot(light)) +
                  0.1 * (0.5 + 0.5 * hit.normal.z());
      count[k] += 1;
    }
  }
  Camouflage c;
  cv::Vec3f* out[2] = {&c.trousers, &c.shirt};
  for (int k = 0; k < 2; ++k) {
    if (count[k] == 0) {
      *out[k] = cv::Vec3f(120, 115, 105);
      continue;
    }
    // Clothes cannot be brighter than white: behind a bright wall the cloth
    // stays a little darker than the wall.
    const cv::Vec3d albedo = sum[k] / shade[k];
    for (int c = 0; c < 3; ++c)
      (*out[k])[c] = static_cast<float>(std::min(albedo[c], 255.0));
  }
  return c;
}

// The point `beyond` mm past the left or right edge of the camera's picture,
// at the depth of the walking area's centre, on the floor (world mm).
Eigen::Vector2d OutsidePoint(const Camera& camera, double beyond, bool right) {
  const Calibration& cal = camera.calibration();
  const Eigen::Vector3d axis_x = cal.rotation.row(0).transpose();
  Eigen::Vector2d lateral(axis_x.x(), axis_x.y());
  lateral.normalize();
  const double depth = camera.centre().head<2>().norm();
  // Half the picture's width at that depth, widened for the lens' barrel.
  const double half = depth * (cal.width / 2.0) / cal.fx * 1.1;
  return (right ? 1.0 : -1.0) * (half + beyond) * lateral;
}

std::string VisibilityCsv(const Shot& s, const std::vector<double>& visible) {
  std::string out = "frame,source_frame,visible,event\n";
  for (std::size_t f = 0; f < s.poses.size(); ++f) {
    absl::StrAppendFormat(&out, "%d,%d,%.4f,%s\n", f, s.source_frames[f],
                          visible[f], s.events[f]);
  }
  return out;
}

std::string JsonList(const std::vector<int>& v) {
  return absl::StrCat("[", absl::StrJoin(v, ", "), "]");
}

std::string JsonBgr(const cv::Vec3f& c) {
  return absl::StrFormat("[%.1f, %.1f, %.1f]", c[0], c[1], c[2]);
}

}  // namespace

absl::Status CutCase::Validate(int frames) const {
  if (at.size() != lengths.size())
    return Invalid("cuts: at and lengths differ");
  int last = 0;
  for (std::size_t i = 0; i < at.size(); ++i) {
    if (at[i] <= last || at[i] >= frames)
      return Invalid("cuts: each cut must fall inside the video, in order");
    if (lengths[i] < 1 || lengths[i] > 10000)
      return Invalid("cuts: lengths must be in 1..10000 frames");
    last = at[i];
  }
  return absl::OkStatus();
}

absl::Status CamouflageCase::Validate(int video_frames) const {
  if (!Within(start, frames, video_frames) || shirt_from < 0 ||
      shirt_from >= frames)
    return Invalid("camouflage: the stretch must lie inside the video");
  return absl::OkStatus();
}

absl::Status OccluderCase::Validate(int video_frames) const {
  if (!Within(start, frames, video_frames) || frames < 2)
    return Invalid("occluder: the stretch must lie inside the video");
  if (!(distance >= 300 && distance <= 4000))
    return Invalid("occluder: distance must be in 300..4000 mm");
  if (!(panel.width >= 50 && panel.height >= 50 && panel.thickness >= 1))
    return Invalid("occluder: panel too small");
  return absl::OkStatus();
}

absl::Status ExitCase::Validate() const {
  if (!(beyond >= 0 && beyond <= 3000))
    return Invalid("exit: beyond must be in 0..3000 mm");
  if (!(turn_radius >= 200 && turn_radius <= 3000))
    return Invalid("exit: turn_radius must be in 200..3000 mm");
  if (!(start_fraction >= -1 && start_fraction <= 0.6))
    return Invalid("exit: start_fraction must be in -1..0.6");
  return absl::OkStatus();
}

absl::Status HardSuiteOptions::Validate() const {
  SynthOptions standard;
  standard.out_dir = out_dir;
  standard.seed = seed;
  standard.frames = frames;
  standard.train_frames = train_frames;
  standard.background_frames = background_frames;
  standard.cameras = cameras;
  standard.fps = fps;
  standard.jpeg_quality = jpeg_quality;
  if (absl::Status s = standard.Validate(); !s.ok()) return s;
  if (frames < 10) return Invalid("frames must be at least 10");
  if (!(step_variation >= 0 && step_variation <= 0.5))
    return Invalid("step_variation must be in 0..0.5");
  if (!(heading_wander >= 0 && heading_wander <= 3))
    return Invalid("heading_wander must be in 0..3 rad/s");
  if (cmu_asf.empty() != cmu_amc.empty())
    return Invalid("cmu_asf and cmu_amc go together");
  for (const absl::Status& s :
       {cuts.Validate(frames), camouflage.Validate(frames),
        occluder.Validate(frames), exit.Validate()}) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

WalkOptions HardSuiteWalk(const HardSuiteOptions& o, uint64_t seed,
                          int frames) {
  SynthRng rng(Rng::Derive(seed, 1));
  WalkOptions w;
  w.seed = seed;
  w.frames = frames;
  w.fps = o.fps;
  w.speed = rng.Uniform(1200, 1450);
  w.stride_length = rng.Uniform(1350, 1500);
  w.variation = 0.12;
  w.path = WalkPath::kWander;
  w.ellipse_a = 1000;
  w.ellipse_b = 700;
  w.step_variation = o.step_variation;
  w.heading_wander = o.heading_wander;
  // Tighter than the default: the waypoints lie close together, and a wide
  // turn would circle them one way only.
  w.min_turn_radius = 500;
  const double a = rng.Uniform(0, 2 * kPi);
  w.start_position = Eigen::Vector2d(700 * std::cos(a), 500 * std::sin(a));
  w.start_heading = rng.Uniform(0, 2 * kPi);
  return w;
}

HardSuiteOptions HardSuiteOptions::ForFrames(int frames) {
  HardSuiteOptions o;
  const int base = o.frames;
  auto scale = [&](int v) {
    return std::max(1, static_cast<int>(std::lround(static_cast<double>(v) *
                                                    frames / base)));
  };
  o.frames = frames;
  for (int& v : o.cuts.at) v = scale(v);
  for (int& v : o.cuts.lengths) v = scale(v);
  o.camouflage.start = scale(o.camouflage.start);
  o.camouflage.frames = scale(o.camouflage.frames);
  o.camouflage.shirt_from = scale(o.camouflage.shirt_from) - 1;
  o.occluder.start = scale(o.occluder.start);
  o.occluder.frames = std::max(2, scale(o.occluder.frames));
  return o;
}

std::string DefaultCmuAsf() {
  return absl::StrCat(POSESTREAM_CMU_MOCAP_DIR, "/35.asf");
}
std::string DefaultCmuAmc() {
  return absl::StrCat(POSESTREAM_CMU_MOCAP_DIR, "/35_01.amc");
}

absl::Status GenerateHardDataset(
    const HardSuiteOptions& o,
    const std::function<void(const std::string&)>& progress) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  const fs::path root(o.out_dir);
  const bool with_s2 = !o.cmu_asf.empty();
  std::vector<std::string> subjects = {"S1"};
  if (with_s2) subjects.push_back("S2");
  if (absl::Status s = internal::MakeDirs((root / "Background").string());
      !s.ok())
    return s;
  for (const std::string& subject : subjects) {
    for (const char* dir :
         {"Image_Data", "Calibration_Data", "Sync_Data", "Mocap_Data"}) {
      if (absl::Status s = internal::MakeDirs((root / subject / dir).string());
          !s.ok())
        return s;
    }
  }

  // S1 is the standard dataset's subject (same seed, same body and clothes).
  SynthRng subject_rng(Rng::Derive(o.seed, 1));
  const SynthBody s1_body =
      SynthBody::ForHeight(1710 + 80 * subject_rng.Uniform());
  const SynthAppearance s1_look = SynthAppearance::FromSeed(o.seed);
  const SynthAppearance s2_look =
      SynthAppearance::FromSeed(Rng::Derive(o.seed, 2002));

  auto walk =
      [&](uint64_t stream, int frames,
          const SynthBody& body) -> absl::StatusOr<std::vector<WalkFrame>> {
    return GenerateWalk(HardSuiteWalk(o, Rng::Derive(o.seed, stream), frames),
                        body);
  };
  int cut_total = 0;
  for (int l : o.cuts.lengths) cut_total += l;
  absl::StatusOr<std::vector<WalkFrame>> s1_walking =
                                             walk(11, o.frames, s1_body),
                                         s1_cuts = walk(
                                             12, o.frames + cut_total, s1_body),
                                         s1_camo = walk(13, o.frames, s1_body),
                                         s1_occl = walk(14, o.frames, s1_body),
                                         s1_train =
                                             walk(33, o.train_frames, s1_body);
  for (const auto* w : {&s1_walking, &s1_cuts, &s1_camo, &s1_occl, &s1_train}) {
    if (!w->ok()) return w->status();
  }
  CmuWalk cmu;
  std::vector<WalkFrame> s2_train;
  if (with_s2) {
    CmuWalkOptions c;
    c.asf_path = o.cmu_asf;
    c.amc_path = o.cmu_amc;
    c.fps = o.fps;
    // Placement: the heading (10-degree steps) that keeps the walk in the
    // most frames of the worst-placed camera.
    std::vector<Camera> cams;
    for (const std::string& name : o.cameras) {
      absl::StatusOr<Calibration> cal = SynthCalibration(name, o.seed);
      if (!cal.ok()) return cal.status();
      cams.push_back(*Camera::Create(*cal));
    }
    double best_score = -1, best_heading = 0;
    for (int k = 0; k < 36; ++k) {
      c.heading = k * kPi / 18;
      absl::StatusOr<CmuWalk> w = LoadCmuWalk(c);
      if (!w.ok()) return w.status();
      double worst = 1;
      for (const Camera& cam : cams) {
        int inside = 0;
        for (const WalkFrame& f : w->frames) {
          bool all = true;
          for (int j = 0; j < kNumJoints && all; ++j) {
            const auto px = cam.Project(f.joints.col(j));
            all = px && px->x() > 15 && px->y() > 15 &&
                  px->x() < cam.width() - 15 && px->y() < cam.height() - 15;
          }
          inside += all;
        }
        worst = std::min(worst, inside / static_cast<double>(w->frames.size()));
      }
      if (worst > best_score + 1e-9) {
        best_score = worst;
        best_heading = c.heading;
      }
    }
    c.heading = best_heading;
    absl::StatusOr<CmuWalk> w = LoadCmuWalk(c);
    if (!w.ok()) return w.status();
    cmu = std::move(*w);
    // S2's training walk is procedural with S2's own proportions: training on
    // the CMU motion would be tuning on the test.
    absl::StatusOr<std::vector<WalkFrame>> t =
        walk(34, o.train_frames, cmu.body);
    if (!t.ok()) return t.status();
    s2_train = std::move(*t);
  }

  // Motion-only training trials (HumanEva's Walking_3).
  if (absl::Status s = WritePoseCsv(MotionPath(o.out_dir, "S1", "Walking", 3),
                                    internal::ToSequence(*s1_train));
      !s.ok())
    return s;
  if (with_s2) {
    if (absl::Status s = WritePoseCsv(MotionPath(o.out_dir, "S2", "Walking", 3),
                                      internal::ToSequence(s2_train));
        !s.ok())
      return s;
  }

  std::string cases_json;
  auto add_case = [&](const std::string& json) {
    absl::StrAppend(&cases_json, cases_json.empty() ? "" : ",\n", "    ", json);
  };
  std::vector<std::string> camo_json, exit_json;

  for (std::size_t ci = 0; ci < o.cameras.size(); ++ci) {
    const std::string& cam_name = o.cameras[ci];
    absl::StatusOr<SceneRenderer> camera_scene = internal::SetUpCamera(
        o.out_dir, cam_name, ci, subjects, o.seed, o.background_frames, o.fps,
        o.jpeg_quality, progress);
    if (!camera_scene.ok()) return camera_scene.status();
    const SceneRenderer& scene = *camera_scene;
    const Camera& camera = scene.camera();
    const cv::Size size(camera.width(), camera.height());

    struct Planned {
      std::string subject, action;
      int trial;
      Shot shot;
      const SynthBody* body;
      bool test;  // test trials get a visibility sidecar
    };
    std::vector<Planned> plan;
    plan.push_back(
        {"S1", "Walking", 1, PlainShot(*s1_walking, s1_look), &s1_body, true});
    {
      // (a) Cuts: video frame v shows motion frame v plus every stretch left
      // out before it.
      Shot s;
      int skipped = 0;
      std::size_t next = 0;
      for (int v = 0; v < o.frames; ++v) {
        std::string event;
        if (next < o.cuts.at.size() && v == o.cuts.at[next]) {
          skipped += o.cuts.lengths[next++];
          event = "cut";
        }
        s.poses.push_back((*s1_cuts)[v + skipped]);
        s.source_frames.push_back(v + skipped);
        s.events.push_back(event);
        s.occluders.emplace_back();
        s.looks.push_back(s1_look);
      }
      plan.push_back({"S1", "Cuts", 1, std::move(s), &s1_body, true});
    }
    {
      // (b) Camouflage.
      Shot s = PlainShot(*s1_camo, s1_look);
      const CamouflageCase& c = o.camouflage;
      const Camouflage colours =
          CamouflageColours(scene, (*s1_camo)[c.start], s1_body);
      for (int f = c.start; f < c.start + c.frames; ++f) {
        s.looks[f].trousers = colours.trousers;
        if (f >= c.start + c.shirt_from) s.looks[f].shirt = colours.shirt;
        s.events[f] = "camouflage";
      }
      camo_json.push_back(absl::StrCat(
          "\"", cam_name, "\": {\"trousers_bgr\": ", JsonBgr(colours.trousers),
          ", \"shirt_bgr\": ", JsonBgr(colours.shirt), "}"));
      plan.push_back({"S1", "Camouflage", 1, std::move(s), &s1_body, true});
    }
    {
      // (c) Occluder.
      Shot s = PlainShot(*s1_occl, s1_look);
      const OccluderCase& c = o.occluder;
      const Eigen::Vector3d mid =
          (*s1_occl)[c.start + c.frames / 2].joints.col(kPelvis);
      Eigen::Vector2d toward = camera.centre().head<2>() - mid.head<2>();
      const double range = toward.norm();
      toward.normalize();
      const Eigen::Vector2d lateral(-toward.y(), toward.x());
      const Eigen::Vector2d anchor = mid.head<2>() + c.distance * toward;
      // From just outside the picture to just outside on the other side, at
      // the panel's own depth.
      const double depth = range - c.distance;
      const double reach =
          depth * (camera.width() / 2.0) / camera.calibration().fx * 1.1 +
          c.panel.width / 2;
      for (int f = c.start; f < c.start + c.frames; ++f) {
        Panel p = c.panel;
        const double k = (f - c.start) / static_cast<double>(c.frames - 1);
        p.centre = anchor + (-reach + 2 * reach * k) * lateral;
        p.yaw = std::atan2(toward.y(), toward.x());
        s.occluders[f] = p;
        s.events[f] = "occluder";
      }
      plan.push_back({"S1", "Occluder", 1, std::move(s), &s1_body, true});
    }
    {
      // (d) Exit: past the right edge of C1 and C3, the left edge of C2.
      WalkOptions w = HardSuiteWalk(o, Rng::Derive(o.seed, 15), o.frames);
      const bool right = ci % 2 == 0;
      const Eigen::Vector2d out = OutsidePoint(camera, o.exit.beyond, right);
      const Eigen::Vector2d in = o.exit.start_fraction * out;
      w.start_position = in;
      w.start_heading = std::atan2(out.y() - in.y(), out.x() - in.x());
      // Out, round, and back to the middle.
      w.waypoints = {out, Eigen::Vector2d::Zero()};
      w.min_turn_radius = o.exit.turn_radius;
      absl::StatusOr<std::vector<WalkFrame>> motion = GenerateWalk(w, s1_body);
      if (!motion.ok()) return motion.status();
      plan.push_back(
          {"S1", "Exit", 1, PlainShot(*motion, s1_look), &s1_body, true});
      exit_json.push_back(
          absl::StrFormat("\"%s\": {\"outside_point_mm\": [%.0f, %.0f]}",
                          cam_name, out.x(), out.y()));
    }
    plan.push_back(
        {"S1", "Walking", 3, PlainShot(*s1_train, s1_look), &s1_body, false});
    if (with_s2) {
      plan.push_back({"S2", "Walking", 1, PlainShot(cmu.frames, s2_look),
                      &cmu.body, true});
      plan.push_back(
          {"S2", "Walking", 3, PlainShot(s2_train, s2_look), &cmu.body, false});
    }

    for (std::size_t pi = 0; pi < plan.size(); ++pi) {
      Planned& p = plan[pi];
      if (!p.test && !o.training_videos) continue;
      const TrialId id{p.subject, p.action, p.trial, cam_name};
      Shot& s = p.shot;
      SynthRng rng(Rng::Derive(o.seed, 5000 + 100 * pi + ci));
      if (absl::Status st = internal::WriteVideo(
              VideoPath(o.out_dir, id), static_cast<int>(s.poses.size()), size,
              o.fps, o.jpeg_quality,
              [&](int f) {
                return scene.RenderPerson(
                    s.poses[f], *p.body, s.looks[f], rng,
                    s.occluders[f] ? &*s.occluders[f] : nullptr);
              });
          !st.ok())
        return st;
      if (absl::Status st = WritePoseCsv(GroundTruthPath(o.out_dir, id),
                                         internal::ToSequence(s.poses));
          !st.ok())
        return st;
      if (absl::Status st = WriteTextFile(SyncPath(o.out_dir, id), "0 0 1\n");
          !st.ok())
        return st;
      if (p.test) {
        std::vector<double> visible;
        for (std::size_t f = 0; f < s.poses.size(); ++f) {
          visible.push_back(
              VisibleFraction(camera, BuildPersonSolids(s.poses[f], *p.body),
                              s.occluders[f] ? &*s.occluders[f] : nullptr));
          // The exit is where the picture's edge takes some of the person.
          if (p.action == "Exit" && visible.back() < 1) s.events[f] = "exit";
        }
        std::string path = GroundTruthPath(o.out_dir, id);
        path = path.substr(0, path.size() - 4) + ".visibility.csv";
        if (absl::Status st = WriteTextFile(path, VisibilityCsv(s, visible));
            !st.ok())
          return st;
      }
      if (progress) progress(VideoPath(o.out_dir, id));
    }
  }

  add_case(absl::StrFormat(
      "{\"case\": \"varied_walk\", \"trial\": \"S1/Walking_1\", \"frames\": "
      "%d, \"step_variation\": %g, \"heading_wander_rad_s\": %g}",
      o.frames, o.step_variation, o.heading_wander));
  add_case(absl::StrFormat(
      "{\"case\": \"cuts\", \"trial\": \"S1/Cuts_1\", \"frames\": %d, "
      "\"source_frames\": %d, \"at\": %s, \"lengths\": %s}",
      o.frames, o.frames + cut_total, JsonList(o.cuts.at),
      JsonList(o.cuts.lengths)));
  add_case(absl::StrFormat(
      "{\"case\": \"camouflage\", \"trial\": \"S1/Camouflage_1\", \"frames\": "
      "%d, \"start\": %d, \"length\": %d, \"shirt_from\": %d, \"colours\": "
      "{%s}}",
      o.frames, o.camouflage.start, o.camouflage.frames,
      o.camouflage.start + o.camouflage.shirt_from,
      absl::StrJoin(camo_json, ", ")));
  add_case(absl::StrFormat(
      "{\"case\": \"occluder\", \"trial\": \"S1/Occluder_1\", \"frames\": %d, "
      "\"start\": %d, \"length\": %d, \"distance_mm\": %g, \"panel_mm\": [%g, "
      "%g, %g]}",
      o.frames, o.occluder.start, o.occluder.frames, o.occluder.distance,
      o.occluder.panel.width, o.occluder.panel.thickness,
      o.occluder.panel.height));
  add_case(absl::StrFormat(
      "{\"case\": \"exit\", \"trial\": \"S1/Exit_1\", \"frames\": %d, "
      "\"start_fraction\": %g, \"beyond_mm\": %g, \"cameras\": {%s}}",
      o.frames, o.exit.start_fraction, o.exit.beyond,
      absl::StrJoin(exit_json, ", ")));
  if (with_s2) {
    add_case(absl::StrFormat(
        "{\"case\": \"cmu_walk\", \"trial\": \"S2/Walking_1\", \"frames\": %d, "
        "\"source\": \"CMU 35_01.amc, 120 Hz resampled to %g Hz\"}",
        cmu.frames.size(), o.fps));
  }
  std::string subjects_json = absl::StrFormat(
      "\"S1\": {\"height_mm\": %.1f, \"train\": \"Walking_3 (varied walk)\"}",
      s1_body.height);
  if (with_s2) {
    absl::StrAppendFormat(
        &subjects_json,
        ", \"S2\": {\"height_mm\": %.1f, \"train\": \"Walking_3 (varied walk, "
        "CMU 35 proportions)\", \"test\": \"Walking_1 (CMU 35_01)\"}",
        cmu.body.height);
  }
  const std::string info = absl::StrFormat(
      "{\"generator\": \"posestream synth\", \"suite\": \"hard\", \"seed\": "
      "%d, \"frames\": %d, \"train_frames\": %d, \"fps\": %g, \"cameras\": "
      "[\"%s\"],\n  \"subjects\": {%s},\n  \"sidecar\": "
      "\"Mocap_Data/<trial>_(Cn).visibility.csv: frame,source_frame,visible,"
      "event\",\n  \"cases\": [\n%s\n  ]}\n",
      o.seed, o.frames, o.train_frames, o.fps,
      absl::StrJoin(o.cameras, "\", \""), subjects_json, cases_json);
  return WriteTextFile((root / "synth.json").string(), info);
}

}  // namespace posestream::core
