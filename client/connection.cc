#include "client/connection.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "core/support/text_file.h"

namespace posestream::client {
namespace {

constexpr std::size_t kMaxPemBytes = 1 << 20;

absl::StatusOr<std::string> ReadOptional(const std::string& path) {
  if (path.empty()) return std::string();
  return core::ReadTextFile(path, kMaxPemBytes);
}

}  // namespace

bool ClientSecurity::UsesTls() const {
  return !tls_ca_file.empty() || !tls_cert_file.empty() ||
         !tls_key_file.empty();
}

absl::StatusOr<std::unique_ptr<Connection>> Connection::Open(
    const std::string& server, const ClientSecurity& security,
    int max_message_bytes) {
  if (security.tls_cert_file.empty() != security.tls_key_file.empty())
    return absl::InvalidArgumentError(
        "give both --tls_cert and --tls_key, or neither");
  std::unique_ptr<Connection> c(new Connection);
  if (!security.auth_token_file.empty()) {
    absl::StatusOr<std::string> text =
        core::ReadTextFile(security.auth_token_file, 4096);
    if (!text.ok()) return text.status();
    const std::string token(
        absl::StripAsciiWhitespace(text->substr(0, text->find('\n'))));
    if (token.empty())
      return absl::InvalidArgumentError(absl::StrCat(
          security.auth_token_file, ": the first line holds no token"));
    c->authorization_ = absl::StrCat("Bearer ", token);
  }
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(max_message_bytes);
  args.SetMaxReceiveMessageSize(max_message_bytes);
  // Reconnect within a second of a server coming back (gRPC's default backoff
  // grows to two minutes), so that a restart or hand-over costs little.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  std::shared_ptr<grpc::ChannelCredentials> credentials =
      grpc::InsecureChannelCredentials();
  if (security.UsesTls()) {
    grpc::SslCredentialsOptions ssl;
    absl::StatusOr<std::string> ca = ReadOptional(security.tls_ca_file);
    if (!ca.ok()) return ca.status();
    absl::StatusOr<std::string> cert = ReadOptional(security.tls_cert_file);
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadOptional(security.tls_key_file);
    if (!key.ok()) return key.status();
    ssl.pem_root_certs = *ca;  // empty: the system's roots
    ssl.pem_cert_chain = *cert;
    ssl.pem_private_key = *key;
    credentials = grpc::SslCredentials(ssl);
    if (!security.tls_server_name.empty())
      args.SetSslTargetNameOverride(security.tls_server_name);
  }
  c->channel_ = grpc::CreateCustomChannel(server, credentials, args);
  c->stub_ = v1::PoseTracker::NewStub(c->channel_);
  return c;
}

void Connection::Prepare(grpc::ClientContext* ctx,
                         const std::string& session_id) const {
  if (!authorization_.empty())
    ctx->AddMetadata("authorization", authorization_);
  if (!session_id.empty()) ctx->AddMetadata("x-session-id", session_id);
}

}  // namespace posestream::client
