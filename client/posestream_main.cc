// posestream: the user's command line. `posestream COMMAND --flags`.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/overlay.h"
#include "client/project_command.h"
#include "core/synth.h"

// synth
ABSL_FLAG(std::string, out, "", "Output: dataset root (synth), CSV (project), PNG dir or .avi (overlay)");
ABSL_FLAG(uint64_t, seed, 1, "Random seed; the same seed gives the same result");
ABSL_FLAG(int, frames, 600, "synth: frames of each Walking_1 video");
ABSL_FLAG(int, train_frames, 1500, "synth: frames of the Walking_3 training motion and videos");
ABSL_FLAG(int, background_frames, 60, "synth: frames of each background video");
ABSL_FLAG(std::string, cameras, "C1,C2,C3", "synth: comma-separated cameras (C1, C2, C3)");
ABSL_FLAG(bool, training_videos, true, "synth: also render the Walking_3 videos");
// project / overlay
ABSL_FLAG(std::string, calibration, "", "project, overlay: a HumanEva .cal file");
ABSL_FLAG(std::string, joints, "", "project: pose CSV (world mm)");
ABSL_FLAG(std::string, video, "", "overlay: the video to draw on");
ABSL_FLAG(std::vector<std::string>, poses, {}, "overlay: pose CSVs, truth first (green, red, blue, yellow)");
ABSL_FLAG(std::string, range, "", "overlay: frames A:B (inclusive; either side may be empty)");
ABSL_FLAG(int, every, 1, "overlay: draw every n-th frame");

namespace {

constexpr char kUsage[] =
    "posestream COMMAND [flags]\n"
    "commands:\n"
    "  synth    --out DIR [--seed N] [--frames N] [--cameras C1,C2,C3]   write a HumanEva-style dataset\n"
    "  project  --calibration CAL --joints CSV --out CSV2D               project poses to pixels\n"
    "  overlay  --video AVI --calibration CAL --poses CSV[,CSV] --out DIR|FILE.avi [--range A:B] [--every N]\n";

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "posestream: %s\n", std::string(status.message()).c_str());
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

int RunSynth() {
  posestream::core::SynthOptions o;
  o.out_dir = absl::GetFlag(FLAGS_out);
  o.seed = absl::GetFlag(FLAGS_seed);
  o.frames = absl::GetFlag(FLAGS_frames);
  o.train_frames = absl::GetFlag(FLAGS_train_frames);
  o.background_frames = absl::GetFlag(FLAGS_background_frames);
  o.cameras = absl::StrSplit(absl::GetFlag(FLAGS_cameras), ',', absl::SkipEmpty());
  o.training_videos = absl::GetFlag(FLAGS_training_videos);
  const absl::Time start = absl::Now();
  const absl::Status s = posestream::core::GenerateDataset(o, [&](const std::string& path) {
    std::fprintf(stderr, "[%6.1f s] wrote %s\n", absl::ToDoubleSeconds(absl::Now() - start), path.c_str());
  });
  if (!s.ok()) return Fail(s);
  std::printf("dataset written to %s in %.1f s\n", o.out_dir.c_str(), absl::ToDoubleSeconds(absl::Now() - start));
  return 0;
}

int RunProject() {
  const std::string cal = absl::GetFlag(FLAGS_calibration), joints = absl::GetFlag(FLAGS_joints),
                    out = absl::GetFlag(FLAGS_out);
  if (cal.empty() || joints.empty() || out.empty()) {
    return Fail(absl::InvalidArgumentError("project: --calibration, --joints and --out are required"));
  }
  if (absl::Status s = posestream::client::ProjectPoseFile(cal, joints, out); !s.ok()) return Fail(s);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int RunOverlay() {
  posestream::client::OverlayOptions o;
  o.video = absl::GetFlag(FLAGS_video);
  o.calibration = absl::GetFlag(FLAGS_calibration);
  o.poses = absl::GetFlag(FLAGS_poses);
  o.out = absl::GetFlag(FLAGS_out);
  o.every = absl::GetFlag(FLAGS_every);
  const std::string range = absl::GetFlag(FLAGS_range);
  if (!range.empty()) {
    const std::vector<std::string> parts = absl::StrSplit(range, ':');
    if (parts.size() != 2 || (!parts[0].empty() && !absl::SimpleAtoi(parts[0], &o.first_frame)) ||
        (!parts[1].empty() && !absl::SimpleAtoi(parts[1], &o.last_frame))) {
      return Fail(absl::InvalidArgumentError(absl::StrCat("overlay: --range must be A:B, got '", range, "'")));
    }
  }
  int64_t written = 0;
  if (absl::Status s = posestream::client::RenderOverlay(o, &written); !s.ok()) return Fail(s);
  std::printf("wrote %lld frames to %s\n", static_cast<long long>(written), o.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(kUsage);
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  if (args.size() != 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string command = args[1];
  if (command == "synth") return RunSynth();
  if (command == "project") return RunProject();
  if (command == "overlay") return RunOverlay();
  std::fprintf(stderr, "posestream: unknown command '%s'\n%s", command.c_str(), kUsage);
  return 2;
}
