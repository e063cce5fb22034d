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
    : options_(options), mean_(std::move(mean)) {
  cv::max(spread, options_.min_spread, threshold_);
  threshold_ *= options_.threshold_sigmas;
}

absl::Status BackgroundModel::CheckFrame(const cv::Mat& frame) const {
  if (frame.type() != CV_8UC3 || frame.size() != mean_.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "frame is %dx%d of type %d, the background model is %dx%d BGR",
        frame.cols, frame.rows, frame.type(), mean_.cols, mean_.rows));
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

void BackgroundModel::RawForegroundIn(const cv::Mat& frame,
                                      const cv::Rect& region,
                                      cv::Mat fg) const {
  const double min_ratio = options_.shadow_min_ratio;
  const double max_chroma = options_.shadow_max_chroma;
  for (int y = region.y; y < region.y + region.height; ++y) {
    const cv::Vec3b* px = frame.ptr<cv::Vec3b>(y) + region.x;
    const cv::Vec3f* mu = mean_.ptr<cv::Vec3f>(y) + region.x;
    const cv::Vec3f* th = threshold_.ptr<cv::Vec3f>(y) + region.x;
    uint8_t* out = fg.ptr<uint8_t>(y - region.y);
    for (int x = 0; x < region.width; ++x) {
      bool differs = false;
      for (int c = 0; c < 3; ++c)
        differs |= std::abs(px[x][c] - mu[x][c]) > th[x][c];
      if (differs && options_.suppress_shadows) {
        const float bright_fg = px[x][0] + px[x][1] + px[x][2] + 1.0f;
        const float bright_bg = mu[x][0] + mu[x][1] + mu[x][2] + 1.0f;
        const float ratio = bright_fg / bright_bg;
        if (ratio >= min_ratio && ratio < 1.0f) {
          float chroma = 0;
          for (int c = 0; c < 3; ++c) {
            chroma = std::max(
                chroma, std::abs(px[x][c] / bright_fg - mu[x][c] / bright_bg));
          }
          if (chroma <= max_chroma) differs = false;
        }
      }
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
