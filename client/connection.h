#ifndef POSESTREAM_CLIENT_CONNECTION_H_
#define POSESTREAM_CLIENT_CONNECTION_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "posestream/v1/tracker.grpc.pb.h"

namespace posestream::client {

// How the client reaches and proves itself to the server; the counterpart of
// posestream-server's --tls_* and --auth_token_file.
struct ClientSecurity {
  std::string tls_ca_file;  // PEM roots to verify the server; empty: plaintext
  std::string tls_cert_file, tls_key_file;  // client certificate (mutual TLS)
  std::string tls_server_name;  // name to check in the server's certificate
  std::string auth_token_file;  // first line: the bearer token
  // Any TLS option set.
  bool UsesTls() const;
};

// One channel to a server and what every call on it carries.
class Connection {
 public:
  static absl::StatusOr<std::unique_ptr<Connection>> Open(
      const std::string& server, const ClientSecurity& security,
      int max_message_bytes = 64 << 20);

  v1::PoseTracker::Stub* tracker() { return stub_.get(); }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  // Adds the bearer token and, when not empty, x-session-id (every RPC of a
  // session carries it, so that a proxy can route on it).
  void Prepare(grpc::ClientContext* ctx,
               const std::string& session_id = "") const;

 private:
  Connection() = default;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::PoseTracker::Stub> stub_;
  std::string authorization_;  // "Bearer TOKEN" or empty
};

}  // namespace posestream::client

#endif  // POSESTREAM_CLIENT_CONNECTION_H_
