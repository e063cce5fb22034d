#ifndef POSESTREAM_SERVER_SNAPSHOT_WRITER_H_
#define POSESTREAM_SERVER_SNAPSHOT_WRITER_H_

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "server/server_metrics.h"
#include "server/snapshot_store.h"

namespace posestream::server {

// Writes snapshots to a store on a thread of its own, so that no frame's
// answer waits for a disk or a network. Per session only the newest request
// is kept: a snapshot that is still pending when a newer one (or a removal)
// comes is replaced, never written. A write that fails stays pending (unless
// replaced) and is tried again after retry_interval, so a store that comes
// back gets every live session's newest snapshot.
class SnapshotWriter {
 public:
  struct Options {
    // Sessions with something pending; a request for another session beyond
    // that is dropped and counted (a client creating and closing sessions in
    // a store outage must not grow the queue without bound).
    int max_pending = 1024;
    std::chrono::milliseconds retry_interval{1000};
  };
  // Makes the snapshot's bytes; runs on the writer's thread, without locks of
  // the caller's, so it must own (or share) what it reads.
  using Encoder = std::function<std::string()>;
  // What is pending for a session: its snapshot, or its removal (no encoder).
  struct Pending {
    Encoder encode;
    bool removal() const { return !encode; }
  };

  // `store` and `metrics` must outlive the writer.
  SnapshotWriter(SnapshotStore* store, ServerMetrics* metrics,
                 const Options& options);
  // Stops; what is still pending is dropped (Flush first to keep it).
  ~SnapshotWriter();

  // False when dropped for a full queue.
  bool Write(const std::string& id, Encoder encode);
  bool Remove(const std::string& id);
  // What a read of session `id` must see before the store's own value.
  std::optional<Pending> Peek(const std::string& id) const;
  // Waits until nothing is pending or being written, or for `timeout`;
  // returns how many snapshots are left unwritten.
  int Flush(std::chrono::milliseconds timeout);

 private:
  bool Enqueue(const std::string& id, Pending pending);
  void Loop();

  SnapshotStore* const store_;
  ServerMetrics* const metrics_;
  const Options options_;
  mutable std::mutex mu_;
  std::condition_variable wake_, idle_;
  std::map<std::string, Pending> pending_;
  std::deque<std::string> order_;  // ids of pending_, oldest request first
  bool busy_ = false;     // a request is being written now
  bool dropping_ = false;  // the queue was full (logged once per episode)
  bool stop_ = false;
  bool failing_ = false;  // the last request failed (only the thread's)
  std::chrono::steady_clock::time_point resume_at_{};  // after a failure
  std::thread thread_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_SNAPSHOT_WRITER_H_
