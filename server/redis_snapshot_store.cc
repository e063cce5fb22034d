#include "server/redis_snapshot_store.h"

#include <hiredis/hiredis.h>
#include <sys/time.h>

#include <csignal>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "server/log.h"

namespace posestream::server {
namespace {

timeval ToTimeval(std::chrono::milliseconds ms) {
  timeval tv;
  tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
  return tv;
}

// SCAN's MATCH is a glob: the prefix's own glob characters must match
// literally.
std::string GlobEscape(absl::string_view s) {
  std::string out;
  for (const char c : s) {
    if (c == '*' || c == '?' || c == '[' || c == ']' || c == '\\')
      out.push_back('\\');
    out.push_back(c);
  }
  return out;
}

absl::string_view TextOf(const redisReply* r) {
  return r->str != nullptr ? absl::string_view(r->str, r->len)
                           : absl::string_view();
}

}  // namespace

absl::StatusOr<RedisAddress> ParseRedisUrl(absl::string_view url) {
  const auto bad = [&url](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(
        "snapshot store '", url.substr(0, 200), "': ", why,
        " (want redis://HOST[:PORT][/DB])"));
  };
  constexpr absl::string_view kScheme = "redis://";
  if (!absl::StartsWith(url, kScheme)) return bad("not a redis:// URL");
  absl::string_view rest = url.substr(kScheme.size());
  if (rest.find('@') != absl::string_view::npos)
    return bad("passwords are not supported");
  RedisAddress a;
  const std::size_t slash = rest.find('/');
  if (slash != absl::string_view::npos) {
    const absl::string_view db = rest.substr(slash + 1);
    if (!db.empty() && (!absl::SimpleAtoi(db, &a.db) || a.db < 0 ||
                        a.db > 9999))
      return bad("the database is not a number in 0..9999");
    rest = rest.substr(0, slash);
  }
  absl::string_view port;
  if (absl::StartsWith(rest, "[")) {  // [v6]:port
    const std::size_t close = rest.find(']');
    if (close == absl::string_view::npos) return bad("unclosed [");
    a.host = std::string(rest.substr(1, close - 1));
    rest = rest.substr(close + 1);
    if (absl::StartsWith(rest, ":")) port = rest.substr(1);
    else if (!rest.empty()) return bad("junk after ]");
  } else {
    const std::size_t colon = rest.find(':');
    a.host = std::string(rest.substr(0, colon));
    if (colon != absl::string_view::npos) port = rest.substr(colon + 1);
  }
  if (a.host.empty()) return bad("no host");
  if (!port.empty() &&
      (!absl::SimpleAtoi(port, &a.port) || a.port < 1 || a.port > 65535))
    return bad("the port is not a number in 1..65535");
  return a;
}

absl::Status RedisSnapshotStore::Options::Validate() const {
  if (absl::StatusOr<RedisAddress> a = ParseRedisUrl(url); !a.ok())
    return a.status();
  if (key_prefix.size() > 256)
    return absl::InvalidArgumentError(
        "the snapshot key prefix is longer than 256 bytes");
  if (expiry.count() < 0)
    return absl::InvalidArgumentError("the snapshot expiry is negative");
  if (timeout.count() < 1 || timeout.count() > 600000)
    return absl::InvalidArgumentError(
        "the snapshot store timeout must be in 1 ms..600 s");
  if (reconnect_interval.count() < 0)
    return absl::InvalidArgumentError("the reconnect interval is negative");
  return absl::OkStatus();
}

void RedisSnapshotStore::ReplyFree::operator()(redisReply* r) const {
  freeReplyObject(r);
}

absl::StatusOr<std::unique_ptr<RedisSnapshotStore>> RedisSnapshotStore::Create(
    const Options& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  // hiredis writes with write(2): to a Redis that has gone away that raises
  // SIGPIPE, whose default action would end the whole server. The write's
  // EPIPE is handled as an unreachable store instead.
  struct sigaction old {};
  if (sigaction(SIGPIPE, nullptr, &old) == 0 && old.sa_handler == SIG_DFL)
    std::signal(SIGPIPE, SIG_IGN);
  return std::unique_ptr<RedisSnapshotStore>(
      new RedisSnapshotStore(options, *ParseRedisUrl(options.url)));
}

RedisSnapshotStore::~RedisSnapshotStore() {
  if (context_ != nullptr) redisFree(context_);
}

std::string RedisSnapshotStore::Describe() const {
  const bool v6 = address_.host.find(':') != std::string::npos;
  return absl::StrCat("redis://", v6 ? "[" : "", address_.host, v6 ? "]" : "",
                      ":", address_.port, "/", address_.db);
}

absl::Status RedisSnapshotStore::FailLocked(const std::string& why) {
  if (context_ != nullptr) {
    redisFree(context_);
    context_ = nullptr;
  }
  next_attempt_ = std::chrono::steady_clock::now() + options_.reconnect_interval;
  if (reachable_) {
    LogLine(absl::StrCat("snapshot store ", Describe(), " is unreachable (",
                         why, "); sessions go on, but their snapshots are not "
                         "written, so a hand-over or crash would lose them; "
                         "reconnecting every ",
                         options_.reconnect_interval.count(), " ms"));
    reachable_ = false;
  }
  return absl::UnavailableError(
      absl::StrCat("snapshot store ", Describe(), ": ", why));
}

absl::Status RedisSnapshotStore::ConnectLocked() {
  if (context_ != nullptr) return absl::OkStatus();
  if (std::chrono::steady_clock::now() < next_attempt_) {
    return absl::UnavailableError(absl::StrCat(
        "snapshot store ", Describe(), " is unreachable (retrying)"));
  }
  context_ = redisConnectWithTimeout(address_.host.c_str(), address_.port,
                                     ToTimeval(options_.timeout));
  if (context_ == nullptr) return FailLocked("cannot allocate a connection");
  if (context_->err) return FailLocked(context_->errstr);
  if (redisSetTimeout(context_, ToTimeval(options_.timeout)) != REDIS_OK)
    return FailLocked(context_->errstr);
  const std::string db = absl::StrCat(address_.db);
  const char* argv[] = {"SELECT", db.c_str()};
  const std::size_t len[] = {6, db.size()};
  Reply r(static_cast<redisReply*>(redisCommandArgv(context_, 2, argv, len)));
  if (r == nullptr) return FailLocked(context_->errstr);
  if (r->type == REDIS_REPLY_ERROR)
    return FailLocked(absl::StrCat("SELECT ", db, ": ", TextOf(r.get())));
  if (!reachable_) {
    LogLine(absl::StrCat("snapshot store ", Describe(), " is reachable again"));
    reachable_ = true;
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<RedisSnapshotStore::Reply>> RedisSnapshotStore::Run(
    const std::vector<Command>& commands) {
  std::lock_guard<std::mutex> lock(mu_);
  if (absl::Status s = ConnectLocked(); !s.ok()) return s;
  for (const Command& c : commands) {
    std::vector<const char*> argv;
    std::vector<std::size_t> len;
    for (const std::string_view a : c) {
      argv.push_back(a.data());
      len.push_back(a.size());
    }
    if (redisAppendCommandArgv(context_, static_cast<int>(argv.size()),
                               argv.data(), len.data()) != REDIS_OK)
      return FailLocked(context_->errstr);
  }
  std::vector<Reply> replies;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    void* r = nullptr;
    if (redisGetReply(context_, &r) != REDIS_OK || r == nullptr)
      return FailLocked(context_->errstr[0] != '\0' ? context_->errstr
                                                    : "no reply");
    replies.emplace_back(static_cast<redisReply*>(r));
  }
  for (const Reply& r : replies) {
    // The connection is fine; Redis refused (out of memory, a read-only
    // replica, ...): the store cannot take snapshots either.
    if (r->type == REDIS_REPLY_ERROR)
      return absl::UnavailableError(absl::StrCat(
          "snapshot store ", Describe(), ": ", TextOf(r.get())));
  }
  return replies;
}

absl::Status RedisSnapshotStore::Ping() { return Run({{"PING"}}).status(); }

absl::Status RedisSnapshotStore::Put(const std::string& id,
                                     std::string_view bytes) {
  const std::string key = KeyOf(id);
  if (options_.expiry.count() == 0) return Run({{"SET", key, bytes}}).status();
  const std::string ms = absl::StrCat(options_.expiry.count());
  return Run({{"SET", key, bytes, "PX", ms}}).status();
}

absl::StatusOr<std::string> RedisSnapshotStore::Get(const std::string& id) {
  const std::string key = KeyOf(id);
  // GETRANGE bounds what Redis sends; it answers "" for a missing key, so
  // EXISTS tells that apart from an empty (damaged) value, in one
  // transaction.
  const std::string last = absl::StrCat(options_.max_bytes);
  absl::StatusOr<std::vector<Reply>> r = Run(
      {{"MULTI"}, {"EXISTS", key}, {"GETRANGE", key, "0", last}, {"EXEC"}});
  if (!r.ok()) return r.status();
  const redisReply* exec = (*r)[3].get();
  if (exec->type != REDIS_REPLY_ARRAY || exec->elements != 2 ||
      exec->element[0]->type != REDIS_REPLY_INTEGER ||
      exec->element[1]->type != REDIS_REPLY_STRING) {
    return absl::UnavailableError(absl::StrCat(
        "snapshot store ", Describe(), ": unexpected reply to GETRANGE"));
  }
  if (exec->element[0]->integer == 0)
    return absl::NotFoundError(absl::StrCat("no snapshot at key ", key));
  const redisReply* value = exec->element[1];
  if (value->len > options_.max_bytes) {
    return absl::ResourceExhaustedError(
        absl::StrCat("snapshot at key ", key, " is larger than the limit of ",
                     options_.max_bytes, " bytes"));
  }
  return std::string(value->str, value->len);
}

absl::Status RedisSnapshotStore::Remove(const std::string& id) {
  return Run({{"DEL", KeyOf(id)}}).status();
}

absl::Status RedisSnapshotStore::SetAside(const std::string& id) {
  const std::string key = KeyOf(id);
  const absl::Status s = Run({{"RENAME", key, key + ":refused"}}).status();
  if (absl::StrContains(s.message(), "no such key")) return absl::OkStatus();
  return s;
}

absl::StatusOr<std::vector<std::string>> RedisSnapshotStore::List() {
  const std::string match = GlobEscape(options_.key_prefix) + "*";
  std::vector<std::string> ids;
  std::string cursor = "0";
  do {
    absl::StatusOr<std::vector<Reply>> r =
        Run({{"SCAN", cursor, "MATCH", match, "COUNT", "1000"}});
    if (!r.ok()) return r.status();
    const redisReply* page = (*r)[0].get();
    if (page->type != REDIS_REPLY_ARRAY || page->elements != 2 ||
        page->element[0]->type != REDIS_REPLY_STRING ||
        page->element[1]->type != REDIS_REPLY_ARRAY) {
      return absl::UnavailableError(absl::StrCat(
          "snapshot store ", Describe(), ": unexpected reply to SCAN"));
    }
    cursor = std::string(TextOf(page->element[0]));
    for (std::size_t i = 0; i < page->element[1]->elements; ++i) {
      const absl::string_view key = TextOf(page->element[1]->element[i]);
      const absl::string_view id = key.substr(
          std::min(key.size(), options_.key_prefix.size()));
      // Not a session's key: one set aside, or another program's.
      if (id.empty() || id.find(':') != absl::string_view::npos) continue;
      ids.emplace_back(id);
    }
  } while (cursor != "0");
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());  // SCAN may repeat
  return ids;
}

}  // namespace posestream::server
