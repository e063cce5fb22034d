// The snapshot writer: the newest request per session wins, a failing store
// keeps it for later, and a full queue drops instead of growing.
#include "server/snapshot_writer.h"

#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>
#include <vector>

namespace posestream::server {
namespace {

using std::chrono::milliseconds;

// A store in memory whose Put can be held (to queue requests behind it) or
// made to fail (an outage).
class FakeStore final : public SnapshotStore {
 public:
  std::string Describe() const override { return "fake"; }
  absl::Status Put(const std::string& id, std::string_view bytes) override {
    std::unique_lock<std::mutex> lock(mu_);
    ++puts_started_;
    cv_.notify_all();
    cv_.wait(lock, [this] { return !hold_; });
    if (down_) return absl::UnavailableError("down");
    values_[id] = std::string(bytes);
    puts_.push_back(std::string(bytes));
    return absl::OkStatus();
  }
  absl::StatusOr<std::string> Get(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = values_.find(id);
    if (it == values_.end()) return absl::NotFoundError(id);
    return it->second;
  }
  absl::Status Remove(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    if (down_) return absl::UnavailableError("down");
    values_.erase(id);
    return absl::OkStatus();
  }
  absl::Status SetAside(const std::string&) override {
    return absl::OkStatus();
  }
  absl::StatusOr<std::vector<std::string>> List() override {
    return std::vector<std::string>();
  }

  void Hold(bool hold) {
    std::lock_guard<std::mutex> lock(mu_);
    hold_ = hold;
    cv_.notify_all();
  }
  void SetDown(bool down) {
    std::lock_guard<std::mutex> lock(mu_);
    down_ = down;
  }
  // Waits (at most 5 s) until `n` Puts have begun.
  bool AwaitPuts(int n) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::seconds(5),
                        [&] { return puts_started_ >= n; });
  }
  std::vector<std::string> puts() {
    std::lock_guard<std::mutex> lock(mu_);
    return puts_;
  }
  bool Has(const std::string& id) { return Get(id).ok(); }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool hold_ = false, down_ = false;
  int puts_started_ = 0;
  std::map<std::string, std::string> values_;
  std::vector<std::string> puts_;
};

SnapshotWriter::Encoder Bytes(const std::string& b) {
  return [b] { return b; };
}

class SnapshotWriterTest : public testing::Test {
 protected:
  std::unique_ptr<ServerMetrics> metrics_ = *ServerMetrics::Create("");
  FakeStore store_;
};

TEST_F(SnapshotWriterTest, OnlyTheNewestPendingSnapshotIsWritten) {
  SnapshotWriter writer(&store_, metrics_.get(), {});
  store_.Hold(true);
  ASSERT_TRUE(writer.Write("a", Bytes("a1")));
  ASSERT_TRUE(store_.AwaitPuts(1));  // a1 is being written
  ASSERT_TRUE(writer.Write("a", Bytes("a2")));
  ASSERT_TRUE(writer.Write("a", Bytes("a3")));
  EXPECT_EQ(writer.Peek("a")->encode(), "a3");  // what a reader must see
  store_.Hold(false);
  EXPECT_EQ(writer.Flush(milliseconds(5000)), 0);
  EXPECT_EQ(store_.puts(), (std::vector<std::string>{"a1", "a3"}));
  EXPECT_FALSE(writer.Peek("a").has_value());
}

TEST_F(SnapshotWriterTest, ARemovalReplacesAPendingWrite) {
  SnapshotWriter writer(&store_, metrics_.get(), {});
  store_.Hold(true);
  ASSERT_TRUE(writer.Write("a", Bytes("a1")));
  ASSERT_TRUE(store_.AwaitPuts(1));
  ASSERT_TRUE(writer.Write("a", Bytes("a2")));
  ASSERT_TRUE(writer.Remove("a"));
  EXPECT_TRUE(writer.Peek("a")->removal());
  store_.Hold(false);
  EXPECT_EQ(writer.Flush(milliseconds(5000)), 0);
  EXPECT_EQ(store_.puts(), (std::vector<std::string>{"a1"}));
  EXPECT_FALSE(store_.Has("a"));  // the removal ran after a1's write
}

TEST_F(SnapshotWriterTest, AFailedWriteIsRetriedWhenTheStoreComesBack) {
  SnapshotWriter::Options o;
  o.retry_interval = milliseconds(20);
  SnapshotWriter writer(&store_, metrics_.get(), o);
  store_.SetDown(true);
  ASSERT_TRUE(writer.Write("a", Bytes("a1")));
  EXPECT_EQ(writer.Flush(milliseconds(200)), 1);  // still pending
  EXPECT_NE(metrics_->Text().find(
                "posestream_snapshot_store_errors_total{op=\"write\"}"),
            std::string::npos);
  store_.SetDown(false);
  EXPECT_EQ(writer.Flush(milliseconds(5000)), 0);
  EXPECT_EQ(*store_.Get("a"), "a1");
}

TEST_F(SnapshotWriterTest, AFullQueueDropsRequestsForOtherSessions) {
  SnapshotWriter::Options o;
  o.max_pending = 2;
  SnapshotWriter writer(&store_, metrics_.get(), o);
  store_.Hold(true);
  ASSERT_TRUE(writer.Write("busy", Bytes("x")));
  ASSERT_TRUE(store_.AwaitPuts(1));  // taken out of the queue
  EXPECT_TRUE(writer.Write("a", Bytes("a1")));
  EXPECT_TRUE(writer.Remove("b"));
  EXPECT_FALSE(writer.Write("c", Bytes("c1")));  // a third session: dropped
  EXPECT_TRUE(writer.Write("a", Bytes("a2")));  // already pending: replaced
  store_.Hold(false);
  EXPECT_EQ(writer.Flush(milliseconds(5000)), 0);
  EXPECT_EQ(*store_.Get("a"), "a2");
  EXPECT_FALSE(store_.Has("c"));
  EXPECT_NE(metrics_->Text().find(
                "posestream_snapshot_store_errors_total{op=\"dropped\"} 1"),
            std::string::npos);
}

}  // namespace
}  // namespace posestream::server
