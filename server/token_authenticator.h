#ifndef POSESTREAM_SERVER_TOKEN_AUTHENTICATOR_H_
#define POSESTREAM_SERVER_TOKEN_AUTHENTICATOR_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace posestream::server {

// Bearer tokens and the identities they stand for, from a token file: one
// `IDENTITY TOKEN` pair per line, `#` comments and blank lines ignored.
// Identities name the owners of sessions.
class TokenAuthenticator {
 public:
  // Limits on a token file (hostile-input limits; the file is the operator's,
  // but a wrong path can point anywhere).
  static constexpr int kMaxTokens = 10000;
  static constexpr std::size_t kMinTokenLength = 16;
  static constexpr std::size_t kMaxTokenLength = 512;

  static absl::StatusOr<TokenAuthenticator> FromFile(const std::string& path);
  // The same from the file's text; `name` is used in messages.
  static absl::StatusOr<TokenAuthenticator> Parse(const std::string& text,
                                                  const std::string& name);

  // The identity of an `authorization` metadata value ("Bearer TOKEN");
  // UNAUTHENTICATED for a missing, malformed or unknown token. Every token is
  // compared in full, so the time taken tells nothing about near misses.
  absl::StatusOr<std::string> Identify(const std::string* authorization) const;
  int size() const { return static_cast<int>(entries_.size()); }

 private:
  struct Entry {
    std::string identity, token;
  };
  std::vector<Entry> entries_;
};

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_TOKEN_AUTHENTICATOR_H_
