#include "core/formats/pose_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/support/text_file.h"

namespace posestream::core {
namespace {

constexpr int kFields = 1 + 3 * kNumJoints;

absl::Status RowError(int line, absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrCat("pose CSV line ", line, ": ", what));
}

}  // namespace

const Joints* PoseSequence::Find(int64_t frame) const {
  const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
  if (it == frames.end() || *it != frame) return nullptr;
  return &poses[it - frames.begin()];
}

void PoseSequence::Append(int64_t frame, const Joints& joints) {
  frames.push_back(frame);
  poses.push_back(joints);
}

std::string PoseCsvHeader() {
  std::string h = "frame";
  for (const auto name : kJointNames) {
    absl::StrAppend(&h, ",", name, "_x,", name, "_y,", name, "_z");
  }
  return h;
}

std::string FormatDouble(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, ec == std::errc() ? end : buf);
}

absl::StatusOr<PoseSequence> ParsePoseCsv(const std::string& text) {
  PoseSequence out;
  const std::string header = PoseCsvHeader();
  int line_no = 0;
  bool seen_header = false;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    line = absl::StripSuffix(line, "\r");
    if (!seen_header) {
      if (line != header) {
        return RowError(
            line_no, absl::StrCat("expected the header '", header.substr(0, 40),
                                  "...' (15 HumanEva joints x,y,z)"));
      }
      seen_header = true;
      continue;
    }
    if (line.empty()) continue;
    const std::vector<absl::string_view> fields = absl::StrSplit(line, ',');
    if (fields.size() != kFields) {
      return RowError(line_no, absl::StrCat("expected ", kFields,
                                            " fields, found ", fields.size()));
    }
    int64_t frame = 0;
    {
      const auto [end, ec] = std::from_chars(
          fields[0].data(), fields[0].data() + fields[0].size(), frame);
      if (ec != std::errc() || end != fields[0].data() + fields[0].size() ||
          frame < 0) {
        return RowError(line_no,
                        absl::StrCat("frame '", fields[0].substr(0, 20),
                                     "' is not a non-negative integer"));
      }
    }
    if (!out.frames.empty() && frame <= out.frames.back()) {
      return RowError(line_no,
                      absl::StrCat("frame ", frame, " does not follow frame ",
                                   out.frames.back(), " (must increase)"));
    }
    Joints joints;
    for (int f = 1; f < kFields; ++f) {
      double v = 0;
      const auto [end, ec] = std::from_chars(
          fields[f].data(), fields[f].data() + fields[f].size(), v);
      if (ec != std::errc() || end != fields[f].data() + fields[f].size() ||
          !std::isfinite(v)) {
        return RowError(line_no, absl::StrCat("field ", f + 1, " '",
                                              fields[f].substr(0, 20),
                                              "' is not a finite number"));
      }
      joints((f - 1) % 3, (f - 1) / 3) = v;
    }
    out.Append(frame, joints);
  }
  if (!seen_header) return RowError(1, "empty file");
  return out;
}

absl::StatusOr<PoseSequence> ReadPoseCsv(const std::string& path,
                                         const PoseCsvOptions& options) {
  absl::StatusOr<std::string> text = ReadTextFile(path, options.max_bytes);
  if (!text.ok()) return text.status();
  absl::StatusOr<PoseSequence> poses = ParsePoseCsv(*text);
  if (!poses.ok()) {
    return absl::Status(poses.status().code(),
                        absl::StrCat(path, ": ", poses.status().message()));
  }
  return poses;
}

std::string FormatPoseCsv(const PoseSequence& poses) {
  std::string out = PoseCsvHeader();
  out += '\n';
  for (std::size_t i = 0; i < poses.size(); ++i) {
    absl::StrAppend(&out, poses.frames[i]);
    for (int j = 0; j < kNumJoints; ++j) {
      for (int c = 0; c < 3; ++c)
        absl::StrAppend(&out, ",", FormatDouble(poses.poses[i](c, j)));
    }
    out += '\n';
  }
  return out;
}

absl::Status WritePoseCsv(const std::string& path, const PoseSequence& poses) {
  return WriteTextFile(path, FormatPoseCsv(poses));
}

std::string FormatProjectionCsv(
    const std::vector<int64_t>& frames, const std::vector<Joints2d>& joints,
    const std::vector<std::array<bool, kNumJoints>>& valid) {
  std::string out = "frame";
  for (const auto name : kJointNames)
    absl::StrAppend(&out, ",", name, "_u,", name, "_v");
  out += '\n';
  for (std::size_t i = 0; i < frames.size(); ++i) {
    absl::StrAppend(&out, frames[i]);
    for (int j = 0; j < kNumJoints; ++j) {
      if (valid[i][j]) {
        absl::StrAppend(&out, ",", FormatDouble(joints[i](0, j)), ",",
                        FormatDouble(joints[i](1, j)));
      } else {
        out += ",,";
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace posestream::core
