// A loopback TCP relay that can go silent: what a network drop looks like to
// both ends. After Freeze() no byte passes in either direction and no socket
// is closed, so neither the client nor the server hears a goodbye (no FIN, no
// RST, no HTTP/2 frame); each notices only when its own timers say so.
#ifndef POSESTREAM_TESTS_SERVER_TCP_RELAY_H_
#define POSESTREAM_TESTS_SERVER_TCP_RELAY_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace posestream::server {

class TcpRelay {
 public:
  // Relays every connection made to port() to 127.0.0.1:target_port.
  explicit TcpRelay(int target_port) : target_port_(target_port) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    listen(listener_, 16);
    socklen_t len = sizeof(a);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { Run(); });
  }
  ~TcpRelay() {
    stop_ = true;
    thread_.join();
    for (int fd : fds_) close(fd);
    close(listener_);
  }
  int port() const { return port_; }
  // From now on nothing passes; the sockets stay open until the relay goes.
  void Freeze() { frozen_ = true; }

 private:
  // Bytes from `from` go to `to`; `open` is false once `from` has closed.
  struct Direction {
    int from, to;
    bool open = true;
  };

  // One thread polls everything with a short timeout, so that it sees stop_
  // within 20 ms whatever the peers do.
  void Run() {
    std::vector<Direction> directions;
    while (!stop_) {
      std::vector<pollfd> p = {{listener_, POLLIN, 0}};
      std::vector<Direction*> polled;
      if (!frozen_) {
        for (Direction& d : directions) {
          if (!d.open) continue;
          p.push_back({d.from, POLLIN, 0});
          polled.push_back(&d);
        }
      }
      if (poll(p.data(), p.size(), 20) <= 0) continue;
      for (std::size_t i = 1; i < p.size() && !frozen_; ++i) {
        if (!(p[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Direction& d = *polled[i - 1];
        char buf[16384];
        const ssize_t n = read(d.from, buf, sizeof(buf));
        if (n <= 0) {
          d.open = false;
          shutdown(d.to, SHUT_WR);  // pass an orderly close on
          continue;
        }
        for (ssize_t sent = 0; sent < n;) {
          const ssize_t w = write(d.to, buf + sent, n - sent);
          if (w <= 0) break;
          sent += w;
        }
      }
      if (p[0].revents & POLLIN) Accept(&directions);
    }
  }
  void Accept(std::vector<Direction>* directions) {
    const int c = accept(listener_, nullptr, nullptr);
    if (c < 0) return;
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(target_port_);
    if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
      close(c);
      close(s);
      return;
    }
    directions->push_back({c, s});
    directions->push_back({s, c});
    fds_.push_back(c);
    fds_.push_back(s);
  }

  const int target_port_;
  int listener_ = -1, port_ = 0;
  std::vector<int> fds_;  // closed by the destructor, after the thread
  std::atomic<bool> stop_{false}, frozen_{false};
  std::thread thread_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_TESTS_SERVER_TCP_RELAY_H_
