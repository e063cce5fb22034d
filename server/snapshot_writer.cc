#include "server/snapshot_writer.h"

#include <pthread.h>
#include <sched.h>

#include "absl/strings/str_cat.h"
#include "server/log.h"

namespace posestream::server {

SnapshotWriter::SnapshotWriter(SnapshotStore* store, ServerMetrics* metrics,
                               const Options& options)
    : store_(store), metrics_(metrics), options_(options) {
  thread_ = std::thread([this] {
    // Woken by a frame's request, a normal thread would often preempt that
    // frame's thread on its own core and encode and write megabytes before
    // the frame's answer went out (a capture's 90th percentile was 2.5-5 ms
    // on 2 busy cores). SCHED_BATCH takes no such wake-up preemption, and
    // still gets its fair share of the cores.
    sched_param none{};
    pthread_setschedparam(pthread_self(), SCHED_BATCH, &none);
    Loop();
  });
}

SnapshotWriter::~SnapshotWriter() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool SnapshotWriter::Write(const std::string& id, Encoder encode) {
  return Enqueue(id, Pending{std::move(encode)});
}

bool SnapshotWriter::Remove(const std::string& id) {
  return Enqueue(id, Pending{});
}

bool SnapshotWriter::Enqueue(const std::string& id, Pending pending) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = pending_.find(id);
    if (it != pending_.end()) {
      it->second = std::move(pending);  // keeps its place in the queue
    } else if (static_cast<int>(pending_.size()) >= options_.max_pending) {
      metrics_->RecordSnapshotStoreError("dropped");
      if (!dropping_) {
        LogLine(absl::StrCat("snapshot queue full (", options_.max_pending,
                             " sessions pending for ", store_->Describe(),
                             "): dropping requests until it drains"));
        dropping_ = true;
      }
      return false;
    } else {
      pending_.emplace(id, std::move(pending));
      order_.push_back(id);
    }
  }
  wake_.notify_one();
  return true;
}

std::optional<SnapshotWriter::Pending> SnapshotWriter::Peek(
    const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = pending_.find(id);
  if (it == pending_.end()) return std::nullopt;
  return it->second;
}

int SnapshotWriter::Flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  // A failure's pause would outlast a short flush: try again at once.
  resume_at_ = {};
  wake_.notify_one();
  idle_.wait_for(lock, timeout, [this] { return pending_.empty() && !busy_; });
  int left = busy_ ? 1 : 0;
  for (const auto& [id, p] : pending_) left += p.removal() ? 0 : 1;
  return left;
}

void SnapshotWriter::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    wake_.wait_until(lock, resume_at_, [this] {
      return stop_ ||
             (!order_.empty() && std::chrono::steady_clock::now() >= resume_at_);
    });
    if (stop_) return;
    if (order_.empty() || std::chrono::steady_clock::now() < resume_at_) {
      // Woken before the pause ended (or with nothing to do): wait again,
      // now without a deadline when the queue is empty.
      if (order_.empty()) {
        wake_.wait(lock, [this] { return stop_ || !order_.empty(); });
      }
      continue;
    }
    const std::string id = std::move(order_.front());
    order_.pop_front();
    Pending job = std::move(pending_.at(id));
    pending_.erase(id);
    busy_ = true;
    lock.unlock();
    absl::Status status;
    if (job.removal()) {
      status = store_->Remove(id);
    } else {
      // Timed with its encoding: both are the writer's work per snapshot.
      const auto start = std::chrono::steady_clock::now();
      const std::string bytes = job.encode();
      status = store_->Put(id, bytes);
      if (status.ok())
        metrics_->RecordSnapshotWritten(
            std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                          start)
                .count(),
            bytes.size());
    }
    if (!status.ok())
      metrics_->RecordSnapshotStoreError(job.removal() ? "remove" : "write");
    if (!status.ok() && !failing_) {
      LogLine(absl::StrCat(
          job.removal() ? "removing the snapshot of session "
                        : "snapshot of session ",
          id, " failed: ", status.ToString(), "; retrying every ",
          options_.retry_interval.count(),
          " ms (further failures are counted in "
          "posestream_snapshot_store_errors_total, not logged)"));
    } else if (status.ok() && failing_) {
      LogLine(absl::StrCat("snapshots are written to ", store_->Describe(),
                           " again"));
    }
    failing_ = !status.ok();
    lock.lock();
    busy_ = false;
    if (!status.ok()) {
      // Try again later unless something newer came meanwhile.
      if (pending_.emplace(id, std::move(job)).second) order_.push_front(id);
      resume_at_ = std::chrono::steady_clock::now() + options_.retry_interval;
    } else if (pending_.empty()) {
      dropping_ = false;
    }
    if (pending_.empty() && !busy_) idle_.notify_all();
  }
}

}  // namespace posestream::server
