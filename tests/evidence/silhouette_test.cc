// The generator, the camera and the CSV agree: background subtraction against
// the background video gives a silhouette that holds every projected
// ground-truth joint.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

#include "core/evidence/background_model.h"
#include "core/evidence/image_evidence.h"
#include "core/formats/humaneva.h"

namespace posestream::core {
namespace {

// POSESTREAM_DATASET measures another generated dataset (e.g. the full-size
// one).
const std::string kDataset = std::getenv("POSESTREAM_DATASET")
                                 ? std::getenv("POSESTREAM_DATASET")
                                 : POSESTREAM_TEST_DATASET;

class SilhouetteTest : public testing::TestWithParam<std::string> {};

TEST_P(SilhouetteTest, HoldsEveryProjectedJointInAlmostEveryFrame) {
  const TrialId id{"S1", "Walking", 1, GetParam()};
  TrialReadOptions need_truth;
  need_truth.require_ground_truth = true;
  absl::StatusOr<TrialData> trial = ReadTrial(kDataset, id, need_truth);
  ASSERT_TRUE(trial.ok()) << trial.status();
  const Camera camera = *Camera::Create(trial->calibration);
  absl::StatusOr<std::vector<cv::Mat>> background =
      ReadVideoFrames(trial->background_path, -1);
  ASSERT_TRUE(background.ok());
  absl::StatusOr<std::unique_ptr<BackgroundModel>> model =
      BackgroundModel::Create({}, *background);
  ASSERT_TRUE(model.ok()) << model.status();
  absl::StatusOr<VideoReader> video = VideoReader::Open(trial->video_path);
  ASSERT_TRUE(video.ok());
  const cv::Mat dilate_kernel =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11});  // 5 px
  cv::Mat frame, dilated;
  int frames = 0, holding = 0;
  for (int64_t f = 0; video->Read(&frame); ++f) {
    const Joints* truth = trial->ground_truth->Find(f);
    if (!truth) continue;
    absl::StatusOr<Silhouette> s = (*model)->Extract(frame);
    ASSERT_TRUE(s.ok()) << s.status();
    cv::dilate(s->mask, dilated, dilate_kernel);
    bool all = true;
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector2d px = *camera.Project(truth->col(j));
      const int u = static_cast<int>(std::lround(px.x())),
                v = static_cast<int>(std::lround(px.y()));
      all &= u >= 0 && v >= 0 && u < dilated.cols && v < dilated.rows &&
             dilated.at<uint8_t>(v, u) != 0;
    }
    ++frames;
    holding += all;
  }
  ASSERT_EQ(frames, static_cast<int>(trial->ground_truth->size()));
  const double fraction = static_cast<double>(holding) / frames;
  RecordProperty("fraction", std::to_string(fraction));
  std::printf(
      "%s: all 15 joints inside the 5 px dilated silhouette in %d of %d frames "
      "(%.1f %%)\n",
      GetParam().c_str(), holding, frames, 100 * fraction);
  EXPECT_GE(fraction, 0.95);
}

INSTANTIATE_TEST_SUITE_P(Cameras, SilhouetteTest,
                         testing::Values("C1", "C2", "C3"));

TEST(BackgroundModelTest, EmptySceneHasNoPersonAndBadInputIsRefused) {
  absl::StatusOr<std::vector<cv::Mat>> background =
      ReadVideoFrames(BackgroundVideoPath(kDataset, "C1"), -1);
  ASSERT_TRUE(background.ok());
  std::vector<cv::Mat> learn(background->begin(), background->begin() + 20);
  absl::StatusOr<std::unique_ptr<BackgroundModel>> model =
      BackgroundModel::Create({}, learn);
  ASSERT_TRUE(model.ok());
  absl::StatusOr<Silhouette> s = (*model)->Extract(background->back());
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->area, 0);
  EXPECT_TRUE(s->bounds.empty());
  EXPECT_FALSE((*model)->Extract(cv::Mat(10, 10, CV_8UC3)).ok());
  EXPECT_FALSE((*model)->Extract(cv::Mat(480, 640, CV_8UC1)).ok());
  BackgroundModel::Options limited;
  limited.max_frames = 5;
  const absl::Status too_many =
      BackgroundModel::Create(limited, learn).status();
  EXPECT_EQ(too_many.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_many.message().find("limit"), std::string::npos);
  EXPECT_FALSE(BackgroundModel::Create({}, {}).ok());
}

// The raw decision, pixel at a time and in the options' doubles, as it was
// written before the test ran a row at a time on float planes.
cv::Mat RawForegroundByDefinition(const cv::Mat& frame, const cv::Mat& mean,
                                  float threshold,
                                  const BackgroundModel::Options& o) {
  cv::Mat fg(frame.size(), CV_8U);
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const cv::Vec3b px = frame.at<cv::Vec3b>(y, x);
      const cv::Vec3b mu = mean.at<cv::Vec3b>(y, x);
      bool differs = false;
      for (int c = 0; c < 3; ++c)
        differs |= std::abs(px[c] - static_cast<float>(mu[c])) > threshold;
      if (differs && o.suppress_shadows) {
        const float bright_fg = px[0] + px[1] + px[2] + 1.0f;
        const float bright_bg =
            static_cast<float>(mu[0]) + mu[1] + mu[2] + 1.0f;
        const float ratio = bright_fg / bright_bg;
        if (ratio >= o.shadow_min_ratio && ratio < 1.0f) {
          float chroma = 0;
          for (int c = 0; c < 3; ++c)
            chroma = std::max(chroma,
                              std::abs(px[c] / bright_fg - mu[c] / bright_bg));
          if (chroma <= o.shadow_max_chroma) differs = false;
        }
      }
      fg.at<uint8_t>(y, x) = differs ? 255 : 0;
    }
  }
  return fg;
}

// Learned from one frame, the model's mean is that frame and every threshold
// threshold_sigmas * min_spread; the frame tested darkens, brightens and
// recolours it by random amounts, so that many pixels fall next to the shadow
// test's bounds (ratio and chroma), which are not floats.
TEST(BackgroundModelTest, TheRawDecisionIsThePixelAtATimeDefinition) {
  std::mt19937 rng(5);
  cv::Mat background(61, 97, CV_8UC3), frame(61, 97, CV_8UC3);
  std::uniform_int_distribution<int> level(0, 255);
  std::uniform_real_distribution<double> ratio(0.3, 1.1), jitter(-6, 6);
  for (int y = 0; y < background.rows; ++y) {
    for (int x = 0; x < background.cols; ++x) {
      cv::Vec3b& b = background.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) b[c] = static_cast<uint8_t>(level(rng));
      const double k = ratio(rng);
      for (int c = 0; c < 3; ++c) {
        frame.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<uint8_t>(
            b[c] * k + (x % 3 == 0 ? jitter(rng) : 0));
      }
    }
  }
  for (const auto& [min_ratio, max_chroma] :
       {std::pair{0.45, 0.04}, std::pair{0.3, 0.1}, std::pair{0.7, 0.013}}) {
    BackgroundModel::Options o;
    o.shadow_min_ratio = min_ratio;
    o.shadow_max_chroma = max_chroma;
    absl::StatusOr<std::unique_ptr<BackgroundModel>> model =
        BackgroundModel::Create(o, {background});
    ASSERT_TRUE(model.ok()) << model.status();
    absl::StatusOr<cv::Mat> fg = (*model)->RawForeground(frame);
    ASSERT_TRUE(fg.ok()) << fg.status();
    const float threshold = static_cast<float>(
        static_cast<float>(o.min_spread) * o.threshold_sigmas);
    const cv::Mat expected =
        RawForegroundByDefinition(frame, background, threshold, o);
    EXPECT_EQ(cv::countNonZero(*fg != expected), 0) << min_ratio;
    const int set = cv::countNonZero(expected);
    EXPECT_GT(set, 0);
    EXPECT_LT(set, expected.total());  // both decisions occur
  }
}

// The render-scale silhouette and distances are computed only around the
// person; they must equal the whole-frame resize and sampling.
// The C1 background frames and the Walking_1 (C1) video of the test dataset.
void OpenWalkingC1(std::vector<cv::Mat>* background,
                   std::optional<VideoReader>* video) {
  absl::StatusOr<std::vector<cv::Mat>> frames =
      ReadVideoFrames(BackgroundVideoPath(kDataset, "C1"), -1);
  ASSERT_TRUE(frames.ok()) << frames.status();
  *background = std::move(*frames);
  const TrialId id{"S1", "Walking", 1, "C1"};
  absl::StatusOr<TrialData> trial = ReadTrial(kDataset, id, {});
  ASSERT_TRUE(trial.ok()) << trial.status();
  absl::StatusOr<VideoReader> reader = VideoReader::Open(trial->video_path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  video->emplace(std::move(*reader));
}

// The walk's first frame and 20 background frames to learn from.
void FirstFrameAndBackground(cv::Mat* frame, std::vector<cv::Mat>* learn) {
  std::vector<cv::Mat> background;
  std::optional<VideoReader> video;
  ASSERT_NO_FATAL_FAILURE(OpenWalkingC1(&background, &video));
  ASSERT_TRUE(video->Read(frame));
  learn->assign(background.begin(), background.begin() + 20);
}

// A solid board larger than the person, apart from them, is not taken for
// the person; with the test off (max_box_fill 1) the largest component wins.
TEST(BackgroundModelTest, ASolidObjectLargerThanThePersonIsNotThePerson) {
  cv::Mat frame;
  std::vector<cv::Mat> learn;
  ASSERT_NO_FATAL_FAILURE(FirstFrameAndBackground(&frame, &learn));
  const auto person = (*BackgroundModel::Create({}, learn))->Extract(frame);
  ASSERT_TRUE(person.ok() && person->area > 0);
  // A board larger than the person's box, on the roomier side of the frame,
  // 20 px clear of them.
  const cv::Rect& p = person->bounds;
  const bool left = p.x > 640 - p.br().x;
  const int w = std::min(2 * p.width, (left ? p.x : 640 - p.br().x) - 30);
  const int h = std::min(400, 2 * p.height);
  const int x = left ? 10 : 630 - w;
  ASSERT_GT(w * h, 2 * p.area());
  cv::rectangle(frame, cv::Rect(x, 40, w, h), cv::Scalar(150, 110, 70),
                cv::FILLED);
  const auto chosen = (*BackgroundModel::Create({}, learn))->Extract(frame);
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ(chosen->bounds, person->bounds);
  BackgroundModel::Options off;
  off.max_box_fill = 1;
  const auto largest = (*BackgroundModel::Create(off, learn))->Extract(frame);
  ASSERT_TRUE(largest.ok());
  EXPECT_EQ(largest->bounds, cv::Rect(x, 40, w, h));
  off.max_box_fill = 0;
  EXPECT_FALSE(BackgroundModel::Create(off, learn).ok());
}

// A board passing in front of the person and touching them makes one
// component with them, which the box-fill test lets through (the person's
// part keeps its fill under 0.8). Given the person's height, the board's
// solid part is cut away and the person's part is the silhouette; without
// it, the union is.
TEST(BackgroundModelTest, ASolidObjectTouchingThePersonIsCutAway) {
  cv::Mat frame;
  std::vector<cv::Mat> learn;
  ASSERT_NO_FATAL_FAILURE(FirstFrameAndBackground(&frame, &learn));
  const auto model = *BackgroundModel::Create({}, learn);
  const auto person = model->Extract(frame);
  ASSERT_TRUE(person.ok() && person->area > 0);
  const cv::Rect& p = person->bounds;
  // A board as tall as the frame allows and 0.6 of the person's height wide,
  // overlapping the person's roomier side by a fifth of their box.
  const bool left = p.x > 640 - p.br().x;
  const int w = static_cast<int>(0.6 * p.height);
  const int overlap = p.width / 5;
  const int x = left ? p.x + overlap - w : p.br().x - overlap;
  const cv::Rect board = cv::Rect(x, 20, w, 440) & cv::Rect(0, 0, 640, 480);
  ASSERT_GT(board.width, p.height / 2);
  cv::rectangle(frame, board, cv::Scalar(150, 110, 70), cv::FILLED);
  const auto joined = model->Extract(frame);
  ASSERT_TRUE(joined.ok());
  EXPECT_EQ(joined->bounds, joined->bounds | board) << "the union is chosen";
  const auto cut = model->Extract(frame, {}, p.height);
  ASSERT_TRUE(cut.ok());
  ASSERT_GT(cut->area, 0);
  EXPECT_EQ(cut->bounds & board, cv::Rect()) << "no pixel of the board left";
  EXPECT_GT(cut->area, person->area / 2) << "most of the person kept";
  EXPECT_EQ(cut->bounds & p, cut->bounds) << "inside the person's own box";
  // The board alone (the person hidden behind it) is no person, and neither
  // is what shows below it when it hides their upper 70 %: a piece shorter
  // than half the person.
  cv::Mat hidden = frame.clone();
  cv::rectangle(hidden, board | p, cv::Scalar(150, 110, 70), cv::FILLED);
  const auto none = model->Extract(hidden, {}, p.height);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->area, 0);
  cv::Mat legs = frame.clone();
  const cv::Rect upper = (board | p) & cv::Rect(0, 0, 640, p.y + 7 * p.height / 10);
  cv::rectangle(legs, upper, cv::Scalar(150, 110, 70), cv::FILLED);
  const auto feet = model->Extract(legs, {}, p.height);
  ASSERT_TRUE(feet.ok());
  EXPECT_EQ(feet->area, 0);
  BackgroundModel::Options off;
  off.max_solid_share = 0;
  const auto union_of_both =
      (*BackgroundModel::Create(off, learn))->Extract(legs, {}, p.height);
  ASSERT_TRUE(union_of_both.ok());
  EXPECT_GT(union_of_both->area, 0) << "without the cut, board and legs";
  // 0 turns the test off.
  const auto off_cut = (*BackgroundModel::Create(off, learn))->Extract(
      frame, {}, p.height);
  ASSERT_TRUE(off_cut.ok());
  EXPECT_EQ(off_cut->bounds, joined->bounds);
  off.max_solid_share = -0.1;
  EXPECT_FALSE(BackgroundModel::Create(off, learn).ok());
}

// No body part is as wide as 0.4 of the person's height: on the walk, the
// test never changes a silhouette, so the standard suite's answers are those
// without it. The evidence carries the height from frame to frame.
TEST(EvidenceTest, TheSolidObjectTestLeavesAWalkerAlone) {
  std::vector<cv::Mat> background;
  std::optional<VideoReader> video;
  ASSERT_NO_FATAL_FAILURE(OpenWalkingC1(&background, &video));
  const auto extractor = *EvidenceExtractor::Create({}, background);
  cv::Mat frame;
  cv::Rect near;
  int height = 0, frames = 0;
  for (int f = 0; f < 120 && video->Read(&frame); ++f) {
    const auto with = extractor->Extract(frame, near, height);
    const auto without = extractor->Extract(frame, near);
    ASSERT_TRUE(with.ok() && without.ok());
    ASSERT_EQ(with->bounds, without->bounds) << "frame " << f;
    ASSERT_EQ(cv::countNonZero(with->silhouette != without->silhouette), 0);
    if (with->has_person) {
      EXPECT_EQ(with->person_height_px,
                std::max(with->bounds.height,
                         static_cast<int>(
                             EvidenceExtractor::kPersonHeightShrink * height)));
      ++frames;
    }
    near = with->bounds;
    height = with->person_height_px;
  }
  EXPECT_GT(frames, 100);
  // A frame without a person keeps the height.
  const auto empty = extractor->Extract(background[0], near, height);
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->has_person);
  EXPECT_EQ(empty->person_height_px, height);
}

TEST(EvidenceTest, RenderScaleImagesEqualTheWholeFrameOnes) {
  std::vector<cv::Mat> background;
  std::optional<VideoReader> video;
  ASSERT_NO_FATAL_FAILURE(OpenWalkingC1(&background, &video));
  absl::StatusOr<std::unique_ptr<EvidenceExtractor>> extractor =
      EvidenceExtractor::Create({}, background);
  ASSERT_TRUE(extractor.ok()) << extractor.status();
  cv::Mat frame;
  int with_person = 0;
  for (int f = 0; f < 40 && video->Read(&frame); ++f) {
    absl::StatusOr<ImageEvidence> e = (*extractor)->Extract(frame);
    ASSERT_TRUE(e.ok()) << e.status();
    with_person += e->has_person;
    cv::Mat whole;
    cv::resize(e->silhouette, whole, e->small_silhouette.size(), 0, 0,
               cv::INTER_AREA);
    cv::threshold(whole, whole, 127, 255, cv::THRESH_BINARY);
    EXPECT_EQ(cv::norm(whole, e->small_silhouette.ToMat(), cv::NORM_INF), 0)
        << "frame " << f;
    // The whole evidence grid's distances (frame px).
    cv::Mat full(e->silhouette.size(), CV_32F, cv::Scalar(e->tau));
    if (!e->roi.empty()) e->distance.copyTo(full(e->roi));
    EXPECT_EQ(cv::norm(DistanceAtRenderScale(full, e->scale * e->reduction),
                       e->small_distance, cv::NORM_INF),
              0)
        << "frame " << f;
  }
  EXPECT_GT(with_person, 30);
}

// The evidence grid halves the frame: its box, areas and distances must
// agree with the full-resolution evidence's to within the coarser grid.
TEST(EvidenceTest, TheHalfGridAgreesWithTheFullResolution) {
  std::vector<cv::Mat> background;
  std::optional<VideoReader> video;
  ASSERT_NO_FATAL_FAILURE(OpenWalkingC1(&background, &video));
  EvidenceExtractor::Options full_options, half_options;
  full_options.reduction = 1;
  half_options.reduction = 2;
  const auto full = *EvidenceExtractor::Create(full_options, background);
  const auto half = *EvidenceExtractor::Create(half_options, background);
  EXPECT_EQ(half->background().size(), cv::Size(320, 240));
  cv::Mat frame;
  int compared = 0;
  for (int f = 0; f < 40 && video->Read(&frame); ++f) {
    const ImageEvidence a = *full->Extract(frame);
    const ImageEvidence b = *half->Extract(frame);
    ASSERT_EQ(a.has_person, b.has_person) << "frame " << f;
    if (!a.has_person) continue;
    ++compared;
    EXPECT_EQ(b.reduction, 2);
    EXPECT_EQ(b.silhouette.size(), cv::Size(320, 240));
    EXPECT_EQ(b.bounds.x % 2 + b.bounds.y % 2 + b.bounds.width % 2 +
                  b.bounds.height % 2,
              0);
    for (const auto& [p, q] : {std::pair{a.bounds.tl(), b.bounds.tl()},
                               std::pair{a.bounds.br(), b.bounds.br()}}) {
      EXPECT_LE(std::abs(p.x - q.x), 4) << "frame " << f;
      EXPECT_LE(std::abs(p.y - q.y), 4) << "frame " << f;
    }
    EXPECT_NEAR(b.small_area, a.small_area, 0.08 * a.small_area)
        << "frame " << f;
    // Distances stay in frame px: their means over the render grid agree.
    EXPECT_NEAR(cv::mean(b.small_distance)[0], cv::mean(a.small_distance)[0],
                1.0)
        << "frame " << f;
  }
  EXPECT_GT(compared, 30);
}

TEST(EvidenceTest, GridOptionsNeverReachFurtherThanInTheFrame) {
  EvidenceExtractor::Options o;  // dilation 5, open 3, close 7, margin 64
  o.reduction = 2;
  const BackgroundModel::Options grid = o.GridBackground();
  EXPECT_EQ(grid.open_size, 1);
  EXPECT_EQ(grid.close_size, 3);
  EXPECT_EQ(grid.min_area, o.background.min_area / 4);
  EXPECT_EQ(grid.search_margin_px, 32);
  EXPECT_EQ(o.GridSize({640, 480}), cv::Size(320, 240));
  o.reduction = 3;
  EXPECT_FALSE(o.Validate().ok());
  o.reduction = 4;
  o.render_scale = 0.5;  // finer than the grid
  EXPECT_FALSE(o.Validate().ok());
  o.render_scale = 0.25;
  EXPECT_TRUE(o.Validate().ok());
}

}  // namespace
}  // namespace posestream::core
