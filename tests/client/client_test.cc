// The client against an in-process server: replay and load, and replay ==
// track.
#include <algorithm>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

#include "client/load_command.h"
#include "client/replay_command.h"
#include "client/track_command.h"
#include "core/formats/humaneva.h"
#include "server/tracker_server.h"

namespace posestream::client {
namespace {

const std::string kDataset = POSESTREAM_TEST_DATASET;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// "confidence,state" of every row of a per_frame.csv (its last two columns).
// The confidence and track_state columns of a per_frame.csv, found by name
// (track writes more columns than replay).
std::vector<std::string> QualityColumns(const std::string& csv) {
  std::vector<std::string> out;
  int confidence = -1, state = -1;
  for (absl::string_view line : absl::StrSplit(csv, '\n', absl::SkipEmpty())) {
    const std::vector<absl::string_view> f = absl::StrSplit(line, ',');
    if (confidence < 0) {
      for (int i = 0; i < static_cast<int>(f.size()); ++i) {
        if (f[i] == "confidence") confidence = i;
        if (f[i] == "track_state") state = i;
      }
      if (confidence < 0 || state < 0) return {"no quality columns"};
    }
    if (static_cast<int>(f.size()) <= std::max(confidence, state)) continue;
    out.push_back(absl::StrCat(f[confidence], ",", f[state]));
  }
  return out;
}

class ClientTest : public testing::Test {
 protected:
  void SetUp() override {
    model_path_ = testing::TempDir() + "/client_walking.model";
    const core::MotionModel model = *core::TrainMotionModel(
        {*core::ReadPoseCsv(core::MotionPath(kDataset, "S1", "Walking", 3))});
    ASSERT_TRUE(core::SaveMotionModel(model_path_, model).ok());
    server::TrackerServer::Options o;
    o.address = "127.0.0.1:0";
    server_ = *server::TrackerServer::Start(o, {{"walking", model}});
  }
  ReplaySource Source() const {
    ReplaySource s;
    s.server = "127.0.0.1:" + std::to_string(server_->port());
    s.dataset = kDataset;
    s.model = "walking";
    s.tracker.set_num_particles(60);
    s.tracker.set_seed(5);
    s.last_frame = 39;
    return s;
  }
  // `posestream track` on what Source() replays, into TempDir() + `out`.
  TrackCommandOptions Track(const std::string& out) const {
    TrackCommandOptions t;
    t.dataset = kDataset;
    t.model = model_path_;
    t.out = testing::TempDir() + out;
    t.max_frames = 40;
    t.filter.num_particles = 60;
    t.filter.seed = 5;
    return t;
  }
  std::string model_path_;
  std::unique_ptr<server::TrackerServer> server_;
};

TEST_F(ClientTest, ReplayWritesItsFilesAndEqualsTrack) {
  ReplayOptions r;
  r.source = Source();
  r.out = testing::TempDir() + "/replay";
  r.progress = false;
  ASSERT_TRUE(RunReplay(r).ok());
  const std::string metrics = Slurp(r.out + "/metrics.json");
  EXPECT_NE(metrics.find("\"frames\": 40"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"frames_failed\": 0"), std::string::npos);
  EXPECT_NE(metrics.find("\"p99\""), std::string::npos);
  const std::string html = Slurp(r.out + "/report.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("data:image/jpeg;base64,"), std::string::npos);

  const TrackCommandOptions t = Track("/track");
  ASSERT_TRUE(RunTrack(t).ok());
  const std::string replayed = Slurp(r.out + "/poses.csv"),
                    tracked = Slurp(t.out + "/poses.csv");
  EXPECT_FALSE(replayed.empty());
  // The track quality the server sends is the one `track` computes: the last
  // two columns (confidence, state) of both per_frame.csv files agree.
  EXPECT_EQ(QualityColumns(Slurp(r.out + "/per_frame.csv")),
            QualityColumns(Slurp(t.out + "/per_frame.csv")));
  EXPECT_EQ(replayed, tracked);  // same frames, decoder, session code and seed
}

// With a smoothing lag the server answers frame t after frame t + K, and the
// stream's half-close answers the last K: the same poses as `track` with the
// lag (the replay keeps K + 1 frames in flight, more than its window of 4).
TEST_F(ClientTest, ReplayWithASmoothingLagEqualsTrackWithIt) {
  constexpr int kLag = 4;
  ReplayOptions r;
  r.source = Source();
  r.source.tracker.set_smoothing_lag(kLag);
  r.out = testing::TempDir() + "/replay_lag";
  r.progress = false;
  ASSERT_TRUE(RunReplay(r).ok());
  EXPECT_NE(Slurp(r.out + "/metrics.json").find("\"frames_failed\": 0"),
            std::string::npos);

  TrackCommandOptions t = Track("/track_lag");
  t.smoothing_lag = kLag;
  ASSERT_TRUE(RunTrack(t).ok());
  const std::string replayed = Slurp(r.out + "/poses.csv");
  EXPECT_EQ(std::count(replayed.begin(), replayed.end(), '\n'), 41);
  EXPECT_EQ(replayed, Slurp(t.out + "/poses.csv"));
  // And not the unsmoothed answers.
  t.smoothing_lag = 0;
  t.out = testing::TempDir() + "/track_no_lag";
  ASSERT_TRUE(RunTrack(t).ok());
  EXPECT_NE(replayed, Slurp(t.out + "/poses.csv"));
}

TEST_F(ClientTest, LoadRunsConcurrentSessions) {
  LoadOptions l;
  l.source = Source();
  l.sessions = 3;
  l.frames = 15;
  l.json = testing::TempDir() + "/load.json";
  l.latency_csv = testing::TempDir() + "/load_latency.csv";
  ASSERT_TRUE(RunLoad(l).ok());
  const std::string json = Slurp(l.json);
  // One row per answer after the header, each with a latency and a send time
  // within the run.
  std::istringstream rows(Slurp(l.latency_csv));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "session,frame_index,sent_s,latency_ms");
  int answers = 0;
  while (std::getline(rows, line)) {
    ++answers;
    const std::vector<std::string> f = absl::StrSplit(line, ',');
    ASSERT_EQ(f.size(), 4u) << line;
    double sent = -1, latency = -1;
    EXPECT_TRUE(absl::SimpleAtod(f[2], &sent) && sent >= 0 && sent < 600)
        << line;
    EXPECT_TRUE(absl::SimpleAtod(f[3], &latency) && latency > 0) << line;
  }
  EXPECT_EQ(answers, 45);
  for (const char* key :
       {"\"sessions\": 3", "\"frames_total\": 45", "\"frames_failed\": 0",
        "\"frames_per_second\"", "\"latency_ms\"", "\"errors_by_code\"",
        "\"per_session\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
}

TEST_F(ClientTest, ReplayRefusesBadInput) {
  ReplayOptions r;
  r.source = Source();
  r.source.model = "nonexistent";
  r.out = testing::TempDir() + "/replay_bad";
  r.progress = false;
  const absl::Status s = RunReplay(r);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("unknown motion model"), std::string::npos) << s;
  r.source = Source();
  r.source.camera = "C9";
  EXPECT_EQ(RunReplay(r).code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace posestream::client
