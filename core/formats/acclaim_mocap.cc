#include "core/formats/acclaim_mocap.h"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <numbers>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/support/text_file.h"

namespace posestream::core {
namespace {

// A file as numbered lines of whitespace-separated tokens; CRLF (as CMU ships
// them) and LF both work.
struct Line {
  int number;
  std::vector<absl::string_view> tokens;
};

std::vector<Line> Tokenise(absl::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  for (absl::string_view raw : absl::StrSplit(text, '\n')) {
    ++number;
    std::vector<absl::string_view> tokens =
        absl::StrSplit(raw, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    if (tokens.empty() || tokens[0][0] == '#') continue;
    lines.push_back({number, std::move(tokens)});
  }
  return lines;
}

absl::Status LineError(const std::string& name, int line,
                       absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(name, ":", line, ": ", what));
}

bool ToDouble(absl::string_view s, double* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(*v);
}

bool ToInt(absl::string_view s, int* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size();
}

std::optional<AcclaimDof> ParseDof(absl::string_view s) {
  const std::string l = absl::AsciiStrToLower(s);
  if (l == "rx") return AcclaimDof::kRx;
  if (l == "ry") return AcclaimDof::kRy;
  if (l == "rz") return AcclaimDof::kRz;
  if (l == "tx") return AcclaimDof::kTx;
  if (l == "ty") return AcclaimDof::kTy;
  if (l == "tz") return AcclaimDof::kTz;
  return std::nullopt;
}

bool ValidAxisOrder(absl::string_view s) {
  const std::string u = absl::AsciiStrToUpper(s);
  return u.size() == 3 && u.find('X') != std::string::npos &&
         u.find('Y') != std::string::npos && u.find('Z') != std::string::npos;
}

// Rotations about X, Y, Z by angles[0..2] (rad), applied in `order` (the first
// letter first): "XYZ" gives Rz Ry Rx.
Eigen::Matrix3d EulerRotation(const Eigen::Vector3d& angles,
                              absl::string_view order) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int axis = std::toupper(static_cast<unsigned char>(c)) - 'X';
    r = Eigen::AngleAxisd(angles[axis], Eigen::Vector3d::Unit(axis))
            .toRotationMatrix() *
        r;
  }
  return r;
}

// Three numbers from tokens[first..first+2].
bool ThreeNumbers(const Line& line, std::size_t first, Eigen::Vector3d* v) {
  if (line.tokens.size() < first + 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!ToDouble(line.tokens[first + i], &(*v)[i])) return false;
  }
  return true;
}

// Rotation (from the file's angles) and translation (ASF units) of one
// frame's values for a bone, given its dof order.
void DofMotion(const std::vector<AcclaimDof>& dofs,
               const std::vector<double>& values, double to_rad,
               Eigen::Vector3d* angles, Eigen::Vector3d* translation) {
  angles->setZero();
  translation->setZero();
  for (std::size_t i = 0; i < dofs.size() && i < values.size(); ++i) {
    const int d = static_cast<int>(dofs[i]);
    if (d < 3)
      (*angles)[d] = values[i] * to_rad;
    else
      (*translation)[d - 3] = values[i];
  }
}

}  // namespace

std::optional<int> AsfSkeleton::BoneIndex(absl::string_view name) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

absl::Status AcclaimReadOptions::Validate() const {
  if (max_bytes < 1 || max_bones < 1 || max_frames < 1)
    return absl::InvalidArgumentError("acclaim: limits must be positive");
  return absl::OkStatus();
}

absl::StatusOr<AsfSkeleton> ParseAsf(absl::string_view text,
                                     const std::string& name,
                                     const AcclaimReadOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (text.size() > options.max_bytes)
    return absl::InvalidArgumentError(absl::StrCat(name, ": file too large"));
  const std::vector<Line> lines = Tokenise(text);
  AsfSkeleton skel;
  // The bones as written; axis angles are kept raw until the angle unit is
  // known for certain (":units" may come anywhere before ":bonedata").
  struct RawBone {
    AsfBone bone;
    Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero();
    int line = 0;
    bool has_length = false, has_direction = false;
  };
  std::vector<RawBone> raw;
  Eigen::Vector3d root_orientation = Eigen::Vector3d::Zero();
  bool seen_root = false, seen_bones = false, seen_hierarchy = false;
  std::vector<int> parents;
  std::string section;
  bool in_bone = false, in_hierarchy = false;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const Line& line = lines[li];
    const absl::string_view key = line.tokens[0];
    if (key[0] == ':') {
      if (in_bone)
        return LineError(name, line.number, "bone block without 'end'");
      section = std::string(key);
      if (section == ":root") seen_root = true;
      if (section == ":bonedata") seen_bones = true;
      if (section == ":hierarchy") {
        seen_hierarchy = true;
        parents.assign(raw.size(), -2);
      }
      if (section == ":version" || section == ":name") continue;
      if (line.tokens.size() > 1 && section != ":documentation")
        return LineError(name, line.number,
                         absl::StrCat("unexpected text after ", section));
      continue;
    }
    if (section == ":units") {
      if (line.tokens.size() != 2)
        return LineError(name, line.number, "units: expected 'name value'");
      if (key == "length") {
        double l;
        if (!ToDouble(line.tokens[1], &l) || l <= 0)
          return LineError(name, line.number,
                           "units: length must be a positive number");
        skel.mm_per_unit = 25.4 / l;
      } else if (key == "angle") {
        const std::string u = absl::AsciiStrToLower(line.tokens[1]);
        if (u != "deg" && u != "rad")
          return LineError(name, line.number,
                           "units: angle must be deg or rad");
        skel.degrees = u == "deg";
      }
    } else if (section == ":documentation" || section == ":version" ||
               section == ":name") {
      continue;
    } else if (section == ":root") {
      if (key == "order") {
        for (std::size_t i = 1; i < line.tokens.size(); ++i) {
          const auto dof = ParseDof(line.tokens[i]);
          if (!dof)
            return LineError(
                name, line.number,
                absl::StrCat("root: unknown dof '", line.tokens[i], "'"));
          skel.root_order.push_back(*dof);
        }
      } else if (key == "axis") {
        if (line.tokens.size() != 2 || !ValidAxisOrder(line.tokens[1]))
          return LineError(name, line.number,
                           "root: axis must be an order such as XYZ");
        skel.root_axis_order = absl::AsciiStrToUpper(line.tokens[1]);
      } else if (key == "position") {
        if (line.tokens.size() != 4 ||
            !ThreeNumbers(line, 1, &skel.root_position))
          return LineError(name, line.number,
                           "root: position needs three numbers");
      } else if (key == "orientation") {
        if (line.tokens.size() != 4 ||
            !ThreeNumbers(line, 1, &root_orientation))
          return LineError(name, line.number,
                           "root: orientation needs three numbers");
      } else {
        return LineError(name, line.number,
                         absl::StrCat("root: unknown field '", key, "'"));
      }
    } else if (section == ":bonedata") {
      if (!in_bone) {
        if (key != "begin")
          return LineError(name, line.number, "expected 'begin' of a bone");
        if (static_cast<int>(raw.size()) >= options.max_bones)
          return LineError(name, line.number, "too many bones");
        raw.push_back({});
        raw.back().line = line.number;
        in_bone = true;
        continue;
      }
      RawBone& b = raw.back();
      const std::string who = b.bone.name.empty()
                                  ? "bone"
                                  : absl::StrCat("bone '", b.bone.name, "'");
      if (key == "end") {
        if (b.bone.name.empty())
          return LineError(name, line.number, "bone without a name");
        if (!b.has_direction || !b.has_length)
          return LineError(name, line.number,
                           absl::StrCat(who, ": needs direction and length"));
        if (skel.BoneIndex(b.bone.name) || b.bone.name == "root")
          return LineError(name, line.number,
                           absl::StrCat(who, ": name used twice"));
        in_bone = false;
        // Name lookups below search `skel.bones`; bones join it as they end.
        skel.bones.push_back(b.bone);
      } else if (key == "id") {
        int id;
        if (line.tokens.size() != 2 || !ToInt(line.tokens[1], &id))
          return LineError(name, line.number, absl::StrCat(who, ": bad id"));
      } else if (key == "name") {
        if (line.tokens.size() != 2)
          return LineError(name, line.number, "bone name must be one word");
        b.bone.name = std::string(line.tokens[1]);
      } else if (key == "direction") {
        Eigen::Vector3d d;
        if (line.tokens.size() != 4 || !ThreeNumbers(line, 1, &d) ||
            d.norm() < 1e-9)
          return LineError(name, line.number,
                           absl::StrCat(who,
                                        ": direction needs three numbers, "
                                        "not all zero"));
        b.bone.direction = d.normalized();
        b.has_direction = true;
      } else if (key == "length") {
        if (line.tokens.size() != 2 ||
            !ToDouble(line.tokens[1], &b.bone.length) || b.bone.length < 0)
          return LineError(name, line.number,
                           absl::StrCat(who, ": length is not a number >= 0"));
        b.has_length = true;
      } else if (key == "axis") {
        if (line.tokens.size() != 5 || !ThreeNumbers(line, 1, &b.axis_angles) ||
            !ValidAxisOrder(line.tokens[4]))
          return LineError(name, line.number,
                           absl::StrCat(who,
                                        ": axis needs three angles and an "
                                        "order such as XYZ"));
        b.bone.axis_order = absl::AsciiStrToUpper(line.tokens[4]);
      } else if (key == "dof") {
        for (std::size_t i = 1; i < line.tokens.size(); ++i) {
          const auto dof = ParseDof(line.tokens[i]);
          if (!dof)
            return LineError(
                name, line.number,
                absl::StrCat(who, ": unsupported dof '", line.tokens[i], "'"));
          b.bone.dofs.push_back(*dof);
        }
      } else if (key == "limits" || key[0] == '(') {
        // Joint limits bound a solver, not playback: read past them.
        continue;
      } else if (key == "bodymass" || key == "cofmass") {
        continue;
      } else {
        return LineError(name, line.number,
                         absl::StrCat(who, ": unknown field '", key, "'"));
      }
    } else if (section == ":hierarchy") {
      if (key == "begin" && !in_hierarchy) {
        in_hierarchy = true;
        continue;
      }
      if (key == "end" && in_hierarchy) {
        in_hierarchy = false;
        continue;
      }
      if (!in_hierarchy)
        return LineError(name, line.number, "hierarchy outside begin/end");
      int parent = -1;
      if (key != "root") {
        const auto p = skel.BoneIndex(key);
        if (!p)
          return LineError(name, line.number,
                           absl::StrCat("hierarchy: unknown bone '", key, "'"));
        parent = *p;
      }
      if (line.tokens.size() < 2)
        return LineError(name, line.number,
                         "hierarchy: parent without children");
      for (std::size_t i = 1; i < line.tokens.size(); ++i) {
        const auto c = skel.BoneIndex(line.tokens[i]);
        if (!c)
          return LineError(
              name, line.number,
              absl::StrCat("hierarchy: unknown bone '", line.tokens[i], "'"));
        if (parents[*c] != -2)
          return LineError(name, line.number,
                           absl::StrCat("hierarchy: bone '", line.tokens[i],
                                        "' has two parents"));
        parents[*c] = parent;
      }
    } else {
      return LineError(name, line.number,
                       absl::StrCat("text outside any section: '", key, "'"));
    }
  }
  const int last = lines.empty() ? 0 : lines.back().number;
  if (in_bone) return LineError(name, last, "bone block without 'end'");
  if (in_hierarchy) return LineError(name, last, "hierarchy without 'end'");
  if (!seen_root || !seen_bones || !seen_hierarchy)
    return LineError(name, last,
                     "needs :root, :bonedata and :hierarchy sections");
  if (skel.root_order.empty())
    return LineError(name, last, "root has no 'order'");
  const double to_rad = skel.degrees ? std::numbers::pi / 180 : 1.0;
  skel.root_orientation =
      EulerRotation(root_orientation * to_rad, skel.root_axis_order);
  for (std::size_t i = 0; i < skel.bones.size(); ++i) {
    skel.bones[i].axis =
        EulerRotation(raw[i].axis_angles * to_rad, skel.bones[i].axis_order);
    if (parents[i] == -2)
      return LineError(name, raw[i].line,
                       absl::StrCat("bone '", skel.bones[i].name,
                                    "' is not in the hierarchy"));
    skel.bones[i].parent = parents[i];
  }
  // Order bones so that each parent comes first (forward kinematics in one
  // pass); a cycle leaves bones unplaced and is refused.
  std::vector<int> order, placed(skel.bones.size(), 0);
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t i = 0; i < skel.bones.size(); ++i) {
      const int p = skel.bones[i].parent;
      if (!placed[i] && (p < 0 || placed[p])) {
        placed[i] = 1;
        order.push_back(static_cast<int>(i));
        progress = true;
      }
    }
  }
  if (order.size() != skel.bones.size())
    return LineError(name, last, "hierarchy has a cycle");
  std::vector<int> new_index(skel.bones.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_index[order[k]] = k;
  std::vector<AsfBone> sorted;
  for (int i : order) {
    sorted.push_back(skel.bones[i]);
    if (sorted.back().parent >= 0)
      sorted.back().parent = new_index[sorted.back().parent];
  }
  skel.bones = std::move(sorted);
  return skel;
}

absl::StatusOr<AsfSkeleton> ReadAsfFile(const std::string& path,
                                        const AcclaimReadOptions& options) {
  absl::StatusOr<std::string> text = ReadTextFile(path, options.max_bytes);
  if (!text.ok()) return text.status();
  return ParseAsf(*text, path, options);
}

absl::StatusOr<AmcMotion> ParseAmc(absl::string_view text,
                                   const std::string& name,
                                   const AsfSkeleton& skeleton,
                                   const AcclaimReadOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (text.size() > options.max_bytes)
    return absl::InvalidArgumentError(absl::StrCat(name, ": file too large"));
  AmcMotion motion;
  std::vector<uint8_t> seen;
  for (const Line& line : Tokenise(text)) {
    const absl::string_view key = line.tokens[0];
    if (key[0] == ':') {
      if (!motion.frames.empty())
        return LineError(name, line.number, "keyword after the first frame");
      if (absl::AsciiStrToUpper(key) == ":RADIANS" && skeleton.degrees)
        return LineError(name, line.number,
                         "AMC in radians for an ASF in degrees");
      continue;
    }
    int number;
    if (line.tokens.size() == 1 && ToInt(key, &number)) {
      if (!motion.frames.empty() && number <= motion.frames.back().number)
        return LineError(name, line.number,
                         absl::StrCat("frame ", number, " does not increase"));
      if (static_cast<int>(motion.frames.size()) >= options.max_frames)
        return LineError(name, line.number, "too many frames");
      AmcFrame frame;
      frame.number = number;
      frame.values.resize(skeleton.bones.size() + 1);
      frame.values[0].assign(skeleton.root_order.size(), 0.0);
      for (std::size_t b = 0; b < skeleton.bones.size(); ++b)
        frame.values[b + 1].assign(skeleton.bones[b].dofs.size(), 0.0);
      motion.frames.push_back(std::move(frame));
      seen.assign(skeleton.bones.size() + 1, 0);
      continue;
    }
    if (motion.frames.empty())
      return LineError(
          name, line.number,
          absl::StrCat("'", key, "' before the first frame number"));
    int slot;
    std::size_t expected;
    if (key == "root") {
      slot = 0;
      expected = skeleton.root_order.size();
    } else {
      const auto b = skeleton.BoneIndex(key);
      if (!b)
        return LineError(name, line.number,
                         absl::StrCat("unknown bone '", key, "'"));
      slot = *b + 1;
      expected = skeleton.bones[*b].dofs.size();
    }
    if (line.tokens.size() - 1 != expected)
      return LineError(name, line.number,
                       absl::StrCat("'", key, "' needs ", expected,
                                    " values, found ", line.tokens.size() - 1));
    if (seen[slot])
      return LineError(name, line.number,
                       absl::StrCat("'", key, "' twice in one frame"));
    seen[slot] = 1;
    std::vector<double>& v = motion.frames.back().values[slot];
    for (std::size_t i = 0; i < expected; ++i) {
      if (!ToDouble(line.tokens[i + 1], &v[i]))
        return LineError(
            name, line.number,
            absl::StrCat("'", key, "': value ", i + 1, " is not a number"));
    }
  }
  if (motion.frames.empty())
    return absl::InvalidArgumentError(absl::StrCat(name, ": no frames"));
  return motion;
}

absl::StatusOr<AmcMotion> ReadAmcFile(const std::string& path,
                                      const AsfSkeleton& skeleton,
                                      const AcclaimReadOptions& options) {
  absl::StatusOr<std::string> text = ReadTextFile(path, options.max_bytes);
  if (!text.ok()) return text.status();
  return ParseAmc(*text, path, skeleton, options);
}

AcclaimPose ForwardKinematics(const AsfSkeleton& skel, const AmcFrame& frame) {
  const double to_rad = skel.degrees ? std::numbers::pi / 180 : 1.0;
  static const std::vector<double> kNone;
  auto values = [&](std::size_t slot) -> const std::vector<double>& {
    return slot < frame.values.size() ? frame.values[slot] : kNone;
  };
  AcclaimPose pose;
  Eigen::Vector3d angles, translation;
  DofMotion(skel.root_order, values(0), to_rad, &angles, &translation);
  const Eigen::Matrix3d root_r = skel.root_orientation *
                                 EulerRotation(angles, skel.root_axis_order) *
                                 skel.root_orientation.transpose();
  pose.root = (skel.root_position + translation) * skel.mm_per_unit;
  pose.bone_end.resize(skel.bones.size());
  pose.bone_rotation.resize(skel.bones.size());
  for (std::size_t b = 0; b < skel.bones.size(); ++b) {
    const AsfBone& bone = skel.bones[b];
    DofMotion(bone.dofs, values(b + 1), to_rad, &angles, &translation);
    const Eigen::Matrix3d parent_r =
        bone.parent < 0 ? root_r : pose.bone_rotation[bone.parent];
    const Eigen::Vector3d& start =
        bone.parent < 0 ? pose.root : pose.bone_end[bone.parent];
    // The dof angles turn the bone about its own axes (C), hence C M C^-1 in
    // the ASF frame.
    pose.bone_rotation[b] = parent_r * bone.axis *
                            EulerRotation(angles, bone.axis_order) *
                            bone.axis.transpose();
    pose.bone_end[b] = start + pose.bone_rotation[b] * bone.direction *
                                   (bone.length * skel.mm_per_unit);
  }
  return pose;
}

AcclaimPose RestPose(const AsfSkeleton& skeleton) {
  return ForwardKinematics(skeleton, AmcFrame{});
}

}  // namespace posestream::core
