#ifndef POSESTREAM_TESTS_SERVER_LOOPBACK_HTTP_H_
#define POSESTREAM_TESTS_SERVER_LOOPBACK_HTTP_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdint>
#include <string>

namespace posestream::server {

// Sends `request` to 127.0.0.1:port over a plain socket and returns the whole
// answer (headers and body), "" if nothing could be sent; reads time out after
// 5 s, so a test never waits longer for a stuck server.
inline std::string LoopbackHttp(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      write(fd, request.data(), request.size()) ==
          static_cast<ssize_t>(request.size())) {
    char buf[4096];
    ssize_t n;
    while ((n = read(fd, buf, sizeof(buf))) > 0) out.append(buf, n);
  }
  close(fd);
  return out;
}

// GET http://127.0.0.1:port/path (HTTP/1.0): the whole answer.
inline std::string LoopbackGet(int port, const std::string& path) {
  return LoopbackHttp(port,
                      "GET " + path + " HTTP/1.0\r\nHost: localhost\r\n\r\n");
}

}  // namespace posestream::server

#endif  // POSESTREAM_TESTS_SERVER_LOOPBACK_HTTP_H_
