#include "core/tracking/motion_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/support/text_file.h"
#include "core/tracking/travel_heading.h"

namespace posestream::core {
namespace {

constexpr char kMagic[] = "posestream-motion-model";
constexpr int kVersion = 1;
constexpr int kLocalDims = 3 * (kNumJoints - 1);
constexpr char kDefaultBoundsSource[] = "defaults (not learned from images)";
// A head-joint-to-ankle distance of 1570 mm belongs to a 1750 mm adult.
constexpr double kHeightPerHeadAnkle = 1750.0 / 1570.0;

Eigen::VectorXd Flatten(const LocalJoints& local) {
  return Eigen::Map<const Eigen::VectorXd>(local.data(), kLocalDims);
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

void MeanStd(const std::vector<double>& v, double* mean, double* sd) {
  *mean = 0;
  *sd = 0;
  if (v.empty()) return;
  for (double x : v) *mean += x;
  *mean /= v.size();
  for (double x : v) *sd += (x - *mean) * (x - *mean);
  *sd = std::sqrt(*sd / v.size());
}

uint64_t Fnv1a(absl::string_view s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void AppendRow(std::string* out, absl::string_view key, const double* v,
               int n) {
  absl::StrAppend(out, key, " ", n);
  for (int i = 0; i < n; ++i) absl::StrAppend(out, " ", FormatDouble(v[i]));
  out->push_back('\n');
}

absl::Status Bad(absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("motion model: ", what));
}

}  // namespace

LocalJoints MotionModel::Reconstruct(
    Eigen::Ref<const Eigen::VectorXd> g) const {
  // Into the result directly: the filter reconstructs every candidate.
  LocalJoints local;
  Eigen::Map<Eigen::VectorXd>(local.data(), local.size()) = mean + basis * g;
  return local;
}

Eigen::Vector3d MotionModel::ReconstructJoint(
    Eigen::Ref<const Eigen::VectorXd> g, int joint) const {
  // Rows of the same product, summed in the same order (motion_model_test
  // checks the bits).
  const int row = 3 * (joint - 1);
  return mean.segment<3>(row) + basis.middleRows<3>(row) * g;
}

Eigen::VectorXd MotionModel::Coefficients(const LocalJoints& local) const {
  return basis.transpose() * (Flatten(local) - mean);
}

void MotionModel::Clamp(Eigen::VectorXd* g) const {
  *g = g->cwiseMax(-g_bound).cwiseMin(g_bound);
}

bool MotionModel::LearnedFromImages() const {
  return joint_bounds.source != kDefaultBoundsSource;
}

absl::Status MotionModel::Validate() const {
  const int d = dims();
  if (mean.size() != kLocalDims || basis.rows() != kLocalDims || d < 1 ||
      d > kLocalDims) {
    return Bad("PCA sizes are inconsistent");
  }
  if (eigenvalues.size() != d || g_bound.size() != d ||
      dynamics.sigma_g.size() != d || dynamics.g_velocity.size() != d) {
    return Bad("per-component vectors do not match the number of components");
  }
  if (sample_g.rows() != d || sample_tilt.cols() != sample_g.cols() ||
      sample_g.cols() < 1) {
    return Bad("training-pose samples are missing or inconsistent");
  }
  if (!mean.allFinite() || !basis.allFinite() || !eigenvalues.allFinite() ||
      !g_bound.allFinite() || !dynamics.sigma_g.allFinite() ||
      !dynamics.g_velocity.allFinite() || !sample_g.allFinite() ||
      !sample_tilt.allFinite()) {
    return Bad("non-finite numbers");
  }
  if ((eigenvalues.array() < 0).any() || (g_bound.array() < 0).any())
    return Bad("negative variances");
  const double spreads[] = {dynamics.sigma_rx, dynamics.sigma_ry,
                            dynamics.sigma_rz, dynamics.sigma_ox,
                            dynamics.sigma_oy, dynamics.sigma_oz,
                            dynamics.speed,    dynamics.pelvis_height};
  for (double s : spreads) {
    if (!std::isfinite(s) || s < 0)
      return Bad("dynamics spreads must be finite and not negative");
  }
  if (!std::isfinite(dynamics.mu_ox + dynamics.mu_oy + dynamics.mu_oz))
    return Bad("non-finite dynamics means");
  if (!(dynamics.pelvis_height_min <= dynamics.pelvis_height_max))
    return Bad("the pelvis height range is empty");
  if (!std::isfinite(dynamics.travel_heading_offset) ||
      !(dynamics.travel_heading_agreement >= 0 &&
        dynamics.travel_heading_agreement <= 1)) {
    return Bad("the travel-heading offset must be finite and its agreement "
               "in [0, 1]");
  }
  if (!(max_pelvis_offset_mm >= 0 && max_pelvis_offset_mm <= 10000))
    return Bad("the pelvis offset must be in 0..10000 mm");
  const JointBounds& b = joint_bounds;
  if (!(b.head_min <= b.head_max && b.foot_min <= b.foot_max) ||
      !std::isfinite(b.head_min + b.head_max + b.foot_min + b.foot_max)) {
    return Bad("criterion II bounds are not intervals");
  }
  return shape.Validate();
}

absl::Status TrainOptions::Validate() const {
  if (!(variance_to_keep > 0 && variance_to_keep <= 1))
    return Bad("variance_to_keep must be in (0, 1]");
  if (max_dims < 1 || max_dims > kLocalDims)
    return Bad("max_dims must be in 1..42");
  if (components < 0 || components > kLocalDims)
    return Bad("components must be in 0..42 (0: by variance_to_keep)");
  if (max_samples < 1 || max_samples > 100000)
    return Bad("max_samples must be in 1..100000");
  return absl::OkStatus();
}

absl::StatusOr<MotionModel> TrainMotionModel(
    const std::vector<PoseSequence>& sequences, const TrainOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  // States of every frame, and the gap-free runs they form.
  std::vector<PoseState> states;
  std::vector<std::vector<int>> runs;
  std::vector<double> head_ankle;
  double max_pelvis_offset = 0;
  for (const PoseSequence& seq : sequences) {
    for (std::size_t i = 0; i < seq.size(); ++i) {
      absl::StatusOr<PoseState> s = StateFromJoints(seq.poses[i]);
      if (!s.ok())
        return Bad(absl::StrCat("training frame ", seq.frames[i], ": ",
                                s.status().message()));
      if (i == 0 || seq.frames[i] != seq.frames[i - 1] + 1) runs.emplace_back();
      runs.back().push_back(static_cast<int>(states.size()));
      states.push_back(*s);
      const Joints& j = seq.poses[i];
      head_ankle.push_back(j(2, kHead) -
                           std::min(j(2, kLAnkle), j(2, kRAnkle)));
      max_pelvis_offset = std::max(max_pelvis_offset, PelvisOffsetFromFeet(j));
    }
  }
  if (states.size() < 10)
    return Bad(
        absl::StrCat("need at least 10 training poses, got ", states.size()));

  MotionModel m;
  m.max_pelvis_offset_mm = max_pelvis_offset;
  const int n = static_cast<int>(states.size());
  Eigen::MatrixXd data(kLocalDims, n);
  for (int i = 0; i < n; ++i) data.col(i) = Flatten(states[i].local);
  m.mean = data.rowwise().mean();
  const Eigen::MatrixXd centred = data.colwise() - m.mean;
  const Eigen::MatrixXd cov = centred * centred.transpose() / n;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  if (eig.info() != Eigen::Success) return Bad("PCA did not converge");
  const Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0);
  const double total = values.sum();
  if (!(total > 0)) return Bad("training poses do not vary");
  int d = 0;
  double kept = 0;
  if (options.components > 0) {
    while (d < options.components) kept += values[d++];
  } else {
    while (d < options.max_dims &&
           (d == 0 || kept / total < options.variance_to_keep))
      kept += values[d++];
  }
  m.explained_variance = kept / total;
  m.basis = eig.eigenvectors().rowwise().reverse().leftCols(d);
  // A deterministic sign for each component: its largest entry is positive.
  for (int k = 0; k < d; ++k) {
    Eigen::Index at;
    m.basis.col(k).cwiseAbs().maxCoeff(&at);
    if (m.basis(at, k) < 0) m.basis.col(k) *= -1;
  }
  m.eigenvalues = values.head(d);
  m.g_bound = 3 * m.eigenvalues.cwiseSqrt();
  const Eigen::MatrixXd g = m.basis.transpose() * centred;  // d x n

  // Dynamics from frame-to-frame differences inside gap-free runs.
  std::vector<double> ax, ay, vz, ox, oy, voz, speed, pelvis_z;
  std::vector<std::vector<double>> ag(d), vg(d);
  for (const auto& run : runs) {
    for (std::size_t k = 0; k < run.size(); ++k) {
      const PoseState& s = states[run[k]];
      ox.push_back(s.orientation.x());
      oy.push_back(s.orientation.y());
      pelvis_z.push_back(s.root.z());
      if (k >= 1) {
        const PoseState& p = states[run[k - 1]];
        vz.push_back(s.root.z() - p.root.z());
        voz.push_back(WrapAngle(s.orientation.z() - p.orientation.z()));
        speed.push_back((s.root - p.root).head<2>().norm());
        for (int c = 0; c < d; ++c)
          vg[c].push_back(g(c, run[k]) - g(c, run[k - 1]));
      }
      if (k >= 2) {
        const PoseState& p = states[run[k - 1]];
        const PoseState& q = states[run[k - 2]];
        ax.push_back(s.root.x() - 2 * p.root.x() + q.root.x());
        ay.push_back(s.root.y() - 2 * p.root.y() + q.root.y());
        for (int c = 0; c < d; ++c)
          ag[c].push_back(g(c, run[k]) - 2 * g(c, run[k - 1]) +
                          g(c, run[k - 2]));
      }
    }
  }
  if (ax.empty())
    return Bad("no gap-free run of 3 frames to learn the dynamics from");
  m.dynamics.sigma_rx = Rms(ax);
  m.dynamics.sigma_ry = Rms(ay);
  m.dynamics.sigma_rz = Rms(vz);
  MeanStd(ox, &m.dynamics.mu_ox, &m.dynamics.sigma_ox);
  MeanStd(oy, &m.dynamics.mu_oy, &m.dynamics.sigma_oy);
  MeanStd(voz, &m.dynamics.mu_oz, &m.dynamics.sigma_oz);
  m.dynamics.sigma_g.resize(d);
  m.dynamics.g_velocity.resize(d);
  for (int c = 0; c < d; ++c) {
    m.dynamics.sigma_g[c] = Rms(ag[c]);
    m.dynamics.g_velocity[c] = Rms(vg[c]);
  }
  double unused_sd;
  MeanStd(speed, &m.dynamics.speed, &unused_sd);
  LearnTravelHeading(runs, states, &m.dynamics);
  std::nth_element(pelvis_z.begin(), pelvis_z.begin() + pelvis_z.size() / 2,
                   pelvis_z.end());
  m.dynamics.pelvis_height = pelvis_z[pelvis_z.size() / 2];
  const auto [lo, hi] = std::minmax_element(pelvis_z.begin(), pelvis_z.end());
  m.dynamics.pelvis_height_min = *lo;
  m.dynamics.pelvis_height_max = *hi;

  std::nth_element(head_ankle.begin(),
                   head_ankle.begin() + head_ankle.size() / 2,
                   head_ankle.end());
  m.shape = BodyShape::ForHeight(head_ankle[head_ankle.size() / 2] *
                                 kHeightPerHeadAnkle);

  const int samples = std::min(options.max_samples, n);
  m.sample_g.resize(d, samples);
  m.sample_tilt.resize(2, samples);
  for (int s = 0; s < samples; ++s) {
    const int i = static_cast<int>(static_cast<int64_t>(s) * n / samples);
    m.sample_g.col(s) = g.col(i);
    m.sample_tilt.col(s) = states[i].orientation.head<2>();
  }
  m.joint_bounds.source = std::string(kDefaultBoundsSource);
  if (absl::Status s = m.Validate(); !s.ok()) return s;
  return m;
}

std::string SerializeMotionModel(const MotionModel& m) {
  std::string out = absl::StrCat(kMagic, " ", kVersion, "\n");
  const int d = m.dims();
  absl::StrAppend(&out, "dims 1 ", d, "\n");
  AppendRow(&out, "explained_variance", &m.explained_variance, 1);
  AppendRow(&out, "mean", m.mean.data(), kLocalDims);
  AppendRow(&out, "basis", m.basis.data(), kLocalDims * d);  // column-major
  AppendRow(&out, "eigenvalues", m.eigenvalues.data(), d);
  AppendRow(&out, "g_bound", m.g_bound.data(), d);
  const Dynamics& y = m.dynamics;
  const double dyn[] = {
      y.sigma_rx,         y.sigma_ry, y.sigma_rz,      y.mu_ox,
      y.sigma_ox,         y.mu_oy,    y.sigma_oy,      y.mu_oz,
      y.sigma_oz,         y.speed,    y.pelvis_height, y.pelvis_height_min,
      y.pelvis_height_max};
  AppendRow(&out, "dynamics", dyn, 13);
  const double travel[] = {y.travel_heading_offset,
                           y.travel_heading_agreement};
  AppendRow(&out, "travel_heading", travel, 2);
  AppendRow(&out, "pelvis_offset", &m.max_pelvis_offset_mm, 1);
  AppendRow(&out, "sigma_g", y.sigma_g.data(), d);
  AppendRow(&out, "g_velocity", y.g_velocity.data(), d);
  std::vector<double> shape;
  for (const PartShape& p : m.shape.parts) {
    shape.insert(shape.end(),
                 {p.proximal_width, p.distal_width, p.proximal_depth,
                  p.distal_depth, p.proximal_extension, p.distal_extension});
  }
  AppendRow(&out, "shape", shape.data(), static_cast<int>(shape.size()));
  const JointBounds& b = m.joint_bounds;
  const double bounds[] = {b.head_min, b.head_max, b.foot_min, b.foot_max};
  AppendRow(&out, "joint_bounds", bounds, 4);
  std::string source = b.source;
  std::replace(source.begin(), source.end(), '\n', ' ');
  absl::StrAppend(&out, "joint_bounds_source ", source, "\n");
  if (!m.training.empty()) {
    std::string training = m.training;
    std::replace(training.begin(), training.end(), '\n', ' ');
    absl::StrAppend(&out, "trained_from ", training, "\n");
  }
  absl::StrAppend(&out, "samples 1 ", m.sample_g.cols(), "\n");
  AppendRow(&out, "sample_g", m.sample_g.data(),
            static_cast<int>(m.sample_g.size()));
  AppendRow(&out, "sample_tilt", m.sample_tilt.data(),
            static_cast<int>(m.sample_tilt.size()));
  absl::StrAppendFormat(&out, "checksum %016x\n", Fnv1a(out));
  return out;
}

absl::StatusOr<MotionModel> ParseMotionModel(const std::string& text) {
  const std::size_t checksum_at = text.rfind("checksum ");
  if (text.rfind(kMagic, 0) != 0)
    return Bad(absl::StrCat("not a motion model (the first line is not '",
                            kMagic, " N')"));
  if (checksum_at == std::string::npos)
    return Bad("truncated: no checksum line");
  const absl::string_view body(text.data(), checksum_at);
  uint64_t stored = 0;
  const std::string hex(absl::StripAsciiWhitespace(
      absl::string_view(text).substr(checksum_at + 9)));
  const auto [end, ec] =
      std::from_chars(hex.data(), hex.data() + hex.size(), stored, 16);
  if (ec != std::errc() || end != hex.data() + hex.size())
    return Bad("damaged checksum line");
  if (stored != Fnv1a(body))
    return Bad("checksum mismatch: the file is damaged or was edited");

  std::map<std::string, std::vector<double>> rows;
  std::string source, training;
  int version = -1;
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(body, '\n', absl::SkipEmpty())) {
    ++line_no;
    if (line_no == 1) {
      const std::vector<absl::string_view> head = absl::StrSplit(line, ' ');
      if (head.size() != 2 || !absl::SimpleAtoi(head[1], &version))
        return Bad("bad first line");
      if (version != kVersion) {
        return Bad(absl::StrCat("version ", version,
                                " is not supported (this build reads version ",
                                kVersion, ")"));
      }
      continue;
    }
    const std::size_t space = line.find(' ');
    const std::string key(line.substr(0, space));
    if (key == "joint_bounds_source" || key == "trained_from") {
      (key == "trained_from" ? training : source) = std::string(
          space == absl::string_view::npos ? "" : line.substr(space + 1));
      continue;
    }
    const std::vector<absl::string_view> tokens =
        absl::StrSplit(line, ' ', absl::SkipEmpty());
    std::size_t count = 0;
    if (tokens.size() < 2 || !absl::SimpleAtoi(tokens[1], &count) ||
        tokens.size() != count + 2) {
      return Bad(absl::StrCat("line ", line_no, " ('", key.substr(0, 20),
                              "') has the wrong number of values"));
    }
    std::vector<double> values(count);
    for (std::size_t i = 0; i < count; ++i) {
      const absl::string_view t = tokens[i + 2];
      const auto [e, err] =
          std::from_chars(t.data(), t.data() + t.size(), values[i]);
      if (err != std::errc() || e != t.data() + t.size() ||
          !std::isfinite(values[i])) {
        return Bad(absl::StrCat("line ", line_no, ": '", t.substr(0, 20),
                                "' is not a finite number"));
      }
    }
    rows[key] = std::move(values);
  }
  auto need =
      [&rows](const char* key,
              std::size_t count) -> absl::StatusOr<const std::vector<double>*> {
    const auto it = rows.find(key);
    if (it == rows.end())
      return Bad(absl::StrCat("section '", key, "' is missing"));
    if (it->second.size() != count) {
      return Bad(absl::StrCat("section '", key, "' has ", it->second.size(),
                              " values, expected ", count));
    }
    return &it->second;
  };
  absl::StatusOr<const std::vector<double>*> dims = need("dims", 1);
  if (!dims.ok()) return dims.status();
  const double dv = (**dims)[0];
  if (!(dv >= 1 && dv <= kLocalDims) || dv != std::floor(dv))
    return Bad("dims must be an integer in 1..42");
  const int d = static_cast<int>(dv);
  absl::StatusOr<const std::vector<double>*> samples = need("samples", 1);
  if (!samples.ok()) return samples.status();
  const double sv = (**samples)[0];
  if (!(sv >= 1 && sv <= 100000) || sv != std::floor(sv))
    return Bad("samples must be an integer in 1..100000");
  const int s = static_cast<int>(sv);

  MotionModel m;
  struct Section {
    const char* key;
    std::size_t count;
  };
  for (const Section& sec : {Section{"explained_variance", 1},
                             {"mean", kLocalDims},
                             {"basis", std::size_t(kLocalDims) * d},
                             {"eigenvalues", std::size_t(d)},
                             {"g_bound", std::size_t(d)},
                             {"dynamics", 13},
                             {"sigma_g", std::size_t(d)},
                             {"g_velocity", std::size_t(d)},
                             {"shape", 6 * kNumBodyParts},
                             {"joint_bounds", 4},
                             {"sample_g", std::size_t(d) * s},
                             {"sample_tilt", 2 * std::size_t(s)}}) {
    if (absl::StatusOr<const std::vector<double>*> r = need(sec.key, sec.count);
        !r.ok())
      return r.status();
  }
  m.explained_variance = rows["explained_variance"][0];
  m.mean = Eigen::Map<Eigen::VectorXd>(rows["mean"].data(), kLocalDims);
  m.basis = Eigen::Map<Eigen::MatrixXd>(rows["basis"].data(), kLocalDims, d);
  m.eigenvalues = Eigen::Map<Eigen::VectorXd>(rows["eigenvalues"].data(), d);
  m.g_bound = Eigen::Map<Eigen::VectorXd>(rows["g_bound"].data(), d);
  const auto& dyn = rows["dynamics"];
  m.dynamics = Dynamics{
      dyn[0],  dyn[1],
      dyn[2],  dyn[3],
      dyn[4],  dyn[5],
      dyn[6],  dyn[7],
      dyn[8],  Eigen::Map<Eigen::VectorXd>(rows["sigma_g"].data(), d),
      dyn[9],  Eigen::Map<Eigen::VectorXd>(rows["g_velocity"].data(), d),
      dyn[10], dyn[11],
      dyn[12]};
  // Optional: models trained before it was learned have no such line, and
  // their filters keep the heading a pure random walk.
  if (const auto t = rows.find("travel_heading"); t != rows.end()) {
    if (t->second.size() != 2)
      return Bad("section 'travel_heading' has the wrong number of values");
    m.dynamics.travel_heading_offset = t->second[0];
    m.dynamics.travel_heading_agreement = t->second[1];
  }
  // Optional too (session 11): without it the filter leaves the balance alone.
  if (const auto t = rows.find("pelvis_offset"); t != rows.end()) {
    if (t->second.size() != 1)
      return Bad("section 'pelvis_offset' has the wrong number of values");
    m.max_pelvis_offset_mm = t->second[0];
  }
  const auto& sh = rows["shape"];
  for (int p = 0; p < kNumBodyParts; ++p) {
    m.shape.parts[p] = PartShape{sh[6 * p],     sh[6 * p + 1], sh[6 * p + 2],
                                 sh[6 * p + 3], sh[6 * p + 4], sh[6 * p + 5]};
  }
  const auto& jb = rows["joint_bounds"];
  m.joint_bounds = JointBounds{jb[0], jb[1], jb[2], jb[3], source};
  m.training = training;
  m.sample_g = Eigen::Map<Eigen::MatrixXd>(rows["sample_g"].data(), d, s);
  m.sample_tilt =
      Eigen::Map<Eigen::Matrix2Xd>(rows["sample_tilt"].data(), 2, s);
  if (absl::Status st = m.Validate(); !st.ok()) return st;
  return m;
}

absl::Status SaveMotionModel(const std::string& path,
                             const MotionModel& model) {
  if (absl::Status s = model.Validate(); !s.ok()) return s;
  return WriteTextFile(path, SerializeMotionModel(model));
}

absl::StatusOr<MotionModel> LoadMotionModel(const std::string& path,
                                            std::size_t max_bytes) {
  absl::StatusOr<std::string> text = ReadTextFile(path, max_bytes);
  if (!text.ok()) return text.status();
  absl::StatusOr<MotionModel> m = ParseMotionModel(*text);
  if (!m.ok())
    return absl::Status(m.status().code(),
                        absl::StrCat(path, ": ", m.status().message()));
  return m;
}

}  // namespace posestream::core
