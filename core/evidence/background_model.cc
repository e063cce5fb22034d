#include "core/evidence/background_model.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/evidence/components.h"

namespace posestream::core {

absl::Status BackgroundModel::Options::Validate() const {
  if (max_frames < 1 || max_frames > 10000)
    return absl::InvalidArgumentError("max_frames must be in 1..10000");
  if (!(threshold_sigmas > 0) || !(min_spread >= 0)) {
    return absl::InvalidArgumentError(
        "threshold_sigmas must be positive and min_spread not negative");
  }
  if (!(shadow_min_ratio > 0 && shadow_min_ratio < 1) ||
      !(shadow_max_chroma >= 0)) {
    return absl::InvalidArgumentError(
        "shadow_min_ratio must be in (0,1), shadow_max_chroma >= 0");
  }
  if (open_size < 0 || close_size < 0 || open_size > 31 || close_size > 31) {
    return absl::InvalidArgumentError(
        "open_size and close_size must be in 0..31");
  }
  if (min_area < 0)
    return absl::InvalidArgumentError("min_area must not be negative");
  if (!(max_box_fill > 0 && max_box_fill <= 1))
    return absl::InvalidArgumentError("max_box_fill must be in (0, 1]");
  if (!(max_solid_share >= 0 && max_solid_share <= 2))
    return absl::InvalidArgumentError("max_solid_share must be in [0, 2]");
  if (search_margin_px < 0)
    return absl::InvalidArgumentError("search_margin_px must not be negative");
  return absl::OkStatus();
}

BackgroundModel::Builder::Builder(const Options& options) : options_(options) {}

absl::Status BackgroundModel::Builder::Add(const cv::Mat& frame) {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  if (frames_ >= options_.max_frames) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "background: more than the limit of %d frames", options_.max_frames));
  }
  if (frames_ == 0) {
    if (frame.type() != CV_8UC3 || frame.empty()) {
      return absl::InvalidArgumentError(
          "background: frame 0 is not an 8-bit BGR image");
    }
    sum_ = cv::Mat::zeros(frame.size(), CV_32SC3);
    sum_sq_ = cv::Mat::zeros(frame.size(), CV_32SC3);
  } else if (frame.type() != CV_8UC3 || frame.size() != sum_.size()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("background: frame %d is not 8-bit BGR of size %dx%d",
                        frames_, sum_.cols, sum_.rows));
  }
  // Integer sums are exact (at most 1000 frames of 255^2), so the order of the
  // frames cannot change the model.
  // The bound is read once: a store to an int32_t may alias frame.cols, and
  // with it in the loop the compiler did not vectorise (16 % of the server's
  // CPU while 8 sessions were created).
  const int values = 3 * frame.cols;
  for (int y = 0; y < frame.rows; ++y) {
    const uint8_t* px = frame.ptr<uint8_t>(y);
    int32_t* sum = sum_.ptr<int32_t>(y);
    int32_t* sum_sq = sum_sq_.ptr<int32_t>(y);
    for (int x = 0; x < values; ++x) {
      const int32_t v = px[x];
      sum[x] += v;
      sum_sq[x] += v * v;
    }
  }
  ++frames_;
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<BackgroundModel>>
BackgroundModel::Builder::Build() {
  if (frames_ == 0) return absl::InvalidArgumentError("background: no frames");
  cv::Mat mean(sum_.size(), CV_32FC3), spread(sum_.size(), CV_32FC3);
  const double n = static_cast<double>(frames_);
  for (int y = 0; y < sum_.rows; ++y) {
    const int32_t* sum = sum_.ptr<int32_t>(y);
    const int32_t* sum_sq = sum_sq_.ptr<int32_t>(y);
    float* mu = mean.ptr<float>(y);
    float* sd = spread.ptr<float>(y);
    for (int x = 0; x < 3 * sum_.cols; ++x) {
      const double m = sum[x] / n;
      mu[x] = static_cast<float>(m);
      sd[x] =
          static_cast<float>(std::sqrt(std::max(0.0, sum_sq[x] / n - m * m)));
    }
  }
  sum_.release();
  sum_sq_.release();
  frames_ = 0;
  return std::unique_ptr<BackgroundModel>(
      new BackgroundModel(options_, mean, spread));
}

absl::StatusOr<std::unique_ptr<BackgroundModel>> BackgroundModel::Create(
    const Options& options, const std::vector<cv::Mat>& frames) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (frames.empty())
    return absl::InvalidArgumentError("background: no frames");
  if (static_cast<int>(frames.size()) > options.max_frames) {
    return absl::InvalidArgumentError(
        absl::StrFormat("background: %d frames, more than the limit of %d",
                        frames.size(), options.max_frames));
  }
  Builder builder(options);
  for (const cv::Mat& frame : frames) {
    if (absl::Status s = builder.Add(frame); !s.ok()) return s;
  }
  return builder.Build();
}

BackgroundModel::BackgroundModel(const Options& options, cv::Mat mean,
                                 const cv::Mat& spread)
    : options_(options) {
  cv::Mat threshold;
  cv::max(spread, options_.min_spread, threshold);
  threshold *= options_.threshold_sigmas;
  cv::split(mean, mean_);
  cv::split(threshold, threshold_);
}

absl::Status BackgroundModel::CheckFrame(const cv::Mat& frame) const {
  if (frame.type() != CV_8UC3 || frame.size() != size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "frame is %dx%d of type %d, the background model is %dx%d BGR",
        frame.cols, frame.rows, frame.type(), size().width, size().height));
  }
  return absl::OkStatus();
}

absl::StatusOr<cv::Mat> BackgroundModel::RawForeground(
    const cv::Mat& frame) const {
  if (absl::Status s = CheckFrame(frame); !s.ok()) return s;
  cv::Mat fg(frame.size(), CV_8U);
  RawForegroundIn(frame, cv::Rect(0, 0, frame.cols, frame.rows), fg);
  return fg;
}

namespace {

// The float bounds that decide as the options' doubles do: for every float
// r, r >= AtLeast(d) exactly when double(r) >= d, and r <= AtMost(d) exactly
// when double(r) <= d. Comparing floats keeps the loop in one lane width.
float AtLeast(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) < d) f = std::nextafter(f, INFINITY);
  return f;
}
float AtMost(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = std::nextafter(f, -INFINITY);
  return f;
}

}  // namespace

void BackgroundModel::RawForegroundIn(const cv::Mat& frame,
                                      const cv::Rect& region,
                                      cv::Mat fg) const {
  const float min_ratio = AtLeast(options_.shadow_min_ratio);
  const float max_chroma = AtMost(options_.shadow_max_chroma);
  const bool suppress = options_.suppress_shadows;
  const int width = region.width;
  std::vector<float> b(width), g(width), r(width);
  for (int y = region.y; y < region.y + region.height; ++y) {
    const uint8_t* px = frame.ptr<uint8_t>(y) + 3 * region.x;
    for (int x = 0; x < width; ++x) {
      b[x] = px[3 * x];
      g[x] = px[3 * x + 1];
      r[x] = px[3 * x + 2];
    }
    const float* mb = mean_[0].ptr<float>(y) + region.x;
    const float* mg = mean_[1].ptr<float>(y) + region.x;
    const float* mr = mean_[2].ptr<float>(y) + region.x;
    const float* tb = threshold_[0].ptr<float>(y) + region.x;
    const float* tg = threshold_[1].ptr<float>(y) + region.x;
    const float* tr = threshold_[2].ptr<float>(y) + region.x;
    uint8_t* out = fg.ptr<uint8_t>(y - region.y);
    // Every term is computed for every pixel (no branch, so it vectorises);
    // each is the same float arithmetic as a pixel-at-a-time test.
    for (int x = 0; x < width; ++x) {
      // Named first: clang refuses `|` between calls' results
      // (-Wbitwise-instead-of-logical), and `||` would branch.
      const bool over_b = std::abs(b[x] - mb[x]) > tb[x];
      const bool over_g = std::abs(g[x] - mg[x]) > tg[x];
      const bool over_r = std::abs(r[x] - mr[x]) > tr[x];
      bool differs = over_b | over_g | over_r;
      // A shadow: darker than the background but at least min_ratio of its
      // brightness, with its colour's proportions kept.
      const float bright_fg = b[x] + g[x] + r[x] + 1.0f;
      const float bright_bg = mb[x] + mg[x] + mr[x] + 1.0f;
      const float ratio = bright_fg / bright_bg;
      const float chroma =
          std::max(std::max(std::abs(b[x] / bright_fg - mb[x] / bright_bg),
                            std::abs(g[x] / bright_fg - mg[x] / bright_bg)),
                   std::abs(r[x] / bright_fg - mr[x] / bright_bg));
      const bool shadow =
          (ratio >= min_ratio) & (ratio < 1.0f) & (chroma <= max_chroma);
      differs &= !(suppress & shadow);
      out[x] = differs ? 255 : 0;
    }
  }
}

absl::StatusOr<Silhouette> BackgroundModel::Extract(
    const cv::Mat& frame, const cv::Rect& near, int person_height_px) const {
  if (absl::Status s = CheckFrame(frame); !s.ok()) return s;
  const int solid_side =
      person_height_px > 0 && options_.max_solid_share > 0
          ? std::max(3, static_cast<int>(std::lround(options_.max_solid_share *
                                                     person_height_px)))
          : 0;
  const cv::Rect full(0, 0, frame.cols, frame.rows);
  const int m = options_.search_margin_px;
  const cv::Rect region =
      near.area() > 0 && m > 0
          ? cv::Rect(near.x - m, near.y - m, near.width + 2 * m,
                     near.height + 2 * m) &
                full
          : full;
  absl::StatusOr<Silhouette> s = ExtractIn(frame, region, solid_side);
  if (!s.ok() || region == full) return s;
  // The person left the searched region (or was not found in it): the whole
  // frame decides. A component within the clean-up kernels of the border may
  // have been cut, so that counts as leaving.
  const int guard = std::max(options_.open_size, options_.close_size) + 1;
  const int x0 = region.x > 0 ? region.x + guard : 0;
  const int y0 = region.y > 0 ? region.y + guard : 0;
  const int x1 =
      region.br().x < full.width ? region.br().x - guard : full.width;
  const int y1 =
      region.br().y < full.height ? region.br().y - guard : full.height;
  const cv::Rect inner(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
  const bool cut = (s->bounds & inner) != s->bounds;
  if (s->area == 0 || cut) return ExtractIn(frame, full, solid_side);
  return s;
}

namespace {

// The label of the person among the components 1..n-1 of `stats` (0: none):
// the largest that is not a solid object, else the largest.
int ChooseComponent(const cv::Mat& stats, int n,
                    const BackgroundModel::Options& options) {
  int best = 0, best_area = 0, person = 0, person_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const double box =
        static_cast<double>(stats.at<int>(i, cv::CC_STAT_WIDTH)) *
        stats.at<int>(i, cv::CC_STAT_HEIGHT);
    if (area > best_area) {
      best = i;
      best_area = area;
    }
    if (area <= options.max_box_fill * box && area > person_area) {
      person = i;
      person_area = area;
    }
  }
  if (person > 0 && person_area >= options.min_area) return person;
  return best_area >= options.min_area ? best : 0;
}

cv::Rect ComponentBox(const cv::Mat& stats, int label) {
  return cv::Rect(stats.at<int>(label, cv::CC_STAT_LEFT),
                  stats.at<int>(label, cv::CC_STAT_TOP),
                  stats.at<int>(label, cv::CC_STAT_WIDTH),
                  stats.at<int>(label, cv::CC_STAT_HEIGHT));
}

// `component` (CV_8U 0/255) without its solid parts: every square of side
// `side` inside it, grown by `seam` px on each side so that the slivers along
// a slanted edge go too. False (and `component` untouched) when no such
// square fits, which is every frame without an occluder touching the person.
bool CutSolidParts(cv::Mat& component, int side, int seam) {
  if (component.cols < side || component.rows < side) return false;
  cv::Mat core;
  const cv::Mat square =
      cv::getStructuringElement(cv::MORPH_RECT, {side, side});
  // Outside the box counts as background, so a person cut by the frame's
  // edge is not taken for wider than the part that shows.
  cv::erode(component, core, square, cv::Point(-1, -1), 1,
            cv::BORDER_CONSTANT, cv::Scalar(0));
  if (cv::countNonZero(core) == 0) return false;
  cv::Mat solid;
  cv::dilate(core, solid,
             cv::getStructuringElement(cv::MORPH_RECT,
                                       {side + 2 * seam, side + 2 * seam}),
             cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  component.setTo(0, solid);
  return true;
}

}  // namespace

absl::StatusOr<Silhouette> BackgroundModel::ExtractIn(
    const cv::Mat& frame, const cv::Rect& region, int solid_side) const {
  Silhouette s;
  try {
    cv::Mat fg(region.size(), CV_8U);
    RawForegroundIn(frame, region, fg);
    if (options_.open_size > 1) {
      cv::morphologyEx(
          fg, fg, cv::MORPH_OPEN,
          cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                    {options_.open_size, options_.open_size}));
    }
    if (options_.close_size > 1) {
      cv::morphologyEx(
          fg, fg, cv::MORPH_CLOSE,
          cv::getStructuringElement(
              cv::MORPH_ELLIPSE, {options_.close_size, options_.close_size}));
    }
    const Components found = LabelComponents(fg);
    int best = ChooseComponent(found.stats, found.count, options_),
        best_area = 0;
    cv::Rect box = best > 0 ? ComponentBox(found.stats, best) : cv::Rect();
    cv::Mat person;  // the chosen component within `box`, 0/255
    if (best > 0) person = found.labels(box) == best;
    if (best > 0 && solid_side > 0 &&
        CutSolidParts(person, solid_side, options_.close_size)) {
      // The person is the largest piece left, of those not solid themselves.
      const Components pieces = LabelComponents(person);
      const cv::Mat& piece_stats = pieces.stats;
      const int piece = ChooseComponent(piece_stats, pieces.count, options_);
      // A piece shorter than half the person (a foot beside the panel) is
      // not enough of them to place a body on.
      if (piece > 0 && 2 * piece_stats.at<int>(piece, cv::CC_STAT_HEIGHT) >=
                           solid_side / options_.max_solid_share) {
        const cv::Rect in_box = ComponentBox(piece_stats, piece);
        person = pieces.labels(in_box) == piece;
        box = in_box + box.tl();
        best_area = piece_stats.at<int>(piece, cv::CC_STAT_AREA);
      } else {
        best = 0;
      }
    } else if (best > 0) {
      best_area = found.stats.at<int>(best, cv::CC_STAT_AREA);
    }
    s.mask = cv::Mat::zeros(frame.size(), CV_8U);
    if (best > 0) {
      s.mask(box + region.tl()).setTo(255, person);
      s.bounds = box + region.tl();
      s.area = best_area;
    }
  } catch (const cv::Exception& e) {
    return absl::InternalError(
        absl::StrCat("foreground extraction: ", e.what()));
  }
  return s;
}

}  // namespace posestream::core
