#ifndef POSESTREAM_SERVER_REDIS_SNAPSHOT_STORE_H_
#define POSESTREAM_SERVER_REDIS_SNAPSHOT_STORE_H_

#include <chrono>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "absl/strings/string_view.h"
#include "server/snapshot_store.h"

struct redisContext;
struct redisReply;

namespace posestream::server {

// Where a redis:// URL points.
struct RedisAddress {
  std::string host;
  int port = 6379;
  int db = 0;
};
// "redis://HOST[:PORT][/DB]"; HOST may be "[v6]". No password, no TLS
// (Debian 12's hiredis 0.14 has no TLS).
absl::StatusOr<RedisAddress> ParseRedisUrl(absl::string_view url);

// Snapshots in Redis (or a server that speaks its protocol): the value of key
// PREFIX + ID, written with an expiry, so that the snapshot of a session that
// nobody resumes goes when the session would have. One set aside is renamed
// PREFIX + ID + ":refused" (keeping its expiry); ids never hold ':'.
//
// One connection, made on first use and again after it fails: while Redis is
// unreachable every call fails fast with UNAVAILABLE, and a new connection is
// tried at most once per reconnect_interval. The first failure and the
// recovery are logged once each, not every call.
class RedisSnapshotStore final : public SnapshotStore {
 public:
  struct Options {
    std::string url;  // redis://HOST[:PORT][/DB]
    std::string key_prefix = "posestream:snapshot:";
    // The keys' expiry; the server gives its session TTL. 0: none.
    std::chrono::milliseconds expiry{300000};
    // For connecting and for each command (a snapshot is a few MB).
    std::chrono::milliseconds timeout{2000};
    std::chrono::milliseconds reconnect_interval{1000};
    // Largest value Get reads back (bytes); Redis is asked for no more.
    std::size_t max_bytes = 256u << 20;
    absl::Status Validate() const;
  };
  // Does not connect: a store that is down at start is tried again later.
  static absl::StatusOr<std::unique_ptr<RedisSnapshotStore>> Create(
      const Options& options);
  ~RedisSnapshotStore() override;

  std::string Describe() const override;
  absl::Status Put(const std::string& id, std::string_view bytes) override;
  absl::StatusOr<std::string> Get(const std::string& id) override;
  absl::Status Remove(const std::string& id) override;
  absl::Status SetAside(const std::string& id) override;
  absl::StatusOr<std::vector<std::string>> List() override;
  // PING: whether Redis answers now (for the log at start).
  absl::Status Ping();

 private:
  struct ReplyFree {
    void operator()(redisReply* r) const;
  };
  using Reply = std::unique_ptr<redisReply, ReplyFree>;
  using Command = std::vector<std::string_view>;

  RedisSnapshotStore(const Options& options, const RedisAddress& address)
      : options_(options), address_(address) {}
  // Sends the commands in one round trip and returns their replies in order;
  // an error reply fails the whole call. Takes mu_.
  absl::StatusOr<std::vector<Reply>> Run(const std::vector<Command>& commands);
  // With mu_ held: a live connection, or why there is none.
  absl::Status ConnectLocked();
  // With mu_ held: drops the connection after `why`, logging the first
  // failure of an outage.
  absl::Status FailLocked(const std::string& why);
  std::string KeyOf(const std::string& id) const {
    return options_.key_prefix + id;
  }

  const Options options_;
  const RedisAddress address_;
  std::mutex mu_;
  redisContext* context_ = nullptr;
  bool reachable_ = true;  // until a call finds otherwise
  std::chrono::steady_clock::time_point next_attempt_{};
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_REDIS_SNAPSHOT_STORE_H_
