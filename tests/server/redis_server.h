// A real redis-server for a test: started on a free loopback port in a temp
// directory, with persistence off, and stopped (or killed, to play an
// outage) by the test.
#ifndef POSESTREAM_TESTS_SERVER_REDIS_SERVER_H_
#define POSESTREAM_TESTS_SERVER_REDIS_SERVER_H_

#include <arpa/inet.h>
#include <hiredis/hiredis.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace posestream::server {

class RedisServer {
 public:
  // The redis-server on PATH (Debian's package redis-server), or "".
  static std::string Binary() {
    const char* path = std::getenv("PATH");
    std::string dirs = path != nullptr ? path : "/usr/bin:/usr/sbin";
    for (std::size_t at = 0; at <= dirs.size();) {
      const std::size_t end = std::min(dirs.find(':', at), dirs.size());
      const std::filesystem::path p =
          std::filesystem::path(dirs.substr(at, end - at)) / "redis-server";
      if (access(p.c_str(), X_OK) == 0) return p.string();
      at = end + 1;
    }
    return "";
  }

  RedisServer() {
    dir_ = std::filesystem::temp_directory_path() /
           ("posestream_redis_" + std::to_string(getpid()) + "_" +
            std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    std::filesystem::create_directories(dir_);
  }
  ~RedisServer() {
    Kill();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // Starts on a free port the first time, on the same port after that (Redis
  // coming back); true once it answers PING (within 5 s).
  bool Start() {
    if (port_ == 0) port_ = FreePort();
    const std::string binary = Binary();
    const std::string port = std::to_string(port_);
    const std::string log = (dir_ / "redis.log").string();
    pid_ = fork();
    if (pid_ == 0) {
      execl(binary.c_str(), binary.c_str(), "--port", port.c_str(), "--bind",
            "127.0.0.1", "--save", "", "--appendonly", "no", "--dir",
            dir_.c_str(), "--logfile", log.c_str(), "--daemonize", "no",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Command({"PING"}) == "PONG") return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // SIGKILL: the store goes away at once, and with it every key.
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  int port() const { return port_; }
  std::string url() const {
    return "redis://127.0.0.1:" + std::to_string(port_) + "/0";
  }

  // One command on a connection of its own; the reply as text (a string,
  // status or error's text, or an integer in decimal), nullopt for nil or
  // when Redis does not answer.
  std::optional<std::string> Command(const std::vector<std::string>& args) {
    timeval tv{1, 0};
    redisContext* c = redisConnectWithTimeout("127.0.0.1", port_, tv);
    if (c == nullptr) return std::nullopt;
    std::optional<std::string> out;
    if (!c->err) {
      redisSetTimeout(c, tv);
      std::vector<const char*> argv;
      std::vector<std::size_t> len;
      for (const std::string& a : args) {
        argv.push_back(a.data());
        len.push_back(a.size());
      }
      auto* r = static_cast<redisReply*>(redisCommandArgv(
          c, static_cast<int>(argv.size()), argv.data(), len.data()));
      if (r != nullptr) {
        if (r->type == REDIS_REPLY_INTEGER)
          out = std::to_string(r->integer);
        else if (r->type != REDIS_REPLY_NIL && r->str != nullptr)
          out = std::string(r->str, r->len);
        freeReplyObject(r);
      }
    }
    redisFree(c);
    return out;
  }

 private:
  static int FreePort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof(a);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    close(fd);
    return ntohs(a.sin_port);
  }

  std::filesystem::path dir_;
  int port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace posestream::server

#endif  // POSESTREAM_TESTS_SERVER_REDIS_SERVER_H_
