#include "server/token_authenticator.h"

#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/support/text_file.h"

namespace posestream::server {
namespace {

// Equal contents, in time that depends only on the lengths.
bool SameBytes(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

bool Printable(const std::string& s) {
  for (const char c : s) {
    if (c <= ' ' || c > '~') return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<TokenAuthenticator> TokenAuthenticator::FromFile(
    const std::string& path) {
  absl::StatusOr<std::string> text = core::ReadTextFile(path, 1 << 20);
  if (!text.ok()) return text.status();
  return Parse(*text, path);
}

absl::StatusOr<TokenAuthenticator> TokenAuthenticator::Parse(
    const std::string& text, const std::string& name) {
  TokenAuthenticator auth;
  std::set<std::string> identities, tokens;
  int line_number = 0;
  for (absl::string_view raw : absl::StrSplit(text, '\n')) {
    ++line_number;
    const std::string line(absl::StripAsciiWhitespace(raw));
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields =
        absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    const std::string where = absl::StrCat(name, ":", line_number, ": ");
    if (fields.size() != 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "expected IDENTITY TOKEN"));
    }
    const std::string& identity = fields[0];
    const std::string& token = fields[1];
    if (!Printable(identity) || identity.size() > 128)
      return absl::InvalidArgumentError(
          absl::StrCat(where, "identity must be 1..128 printable characters"));
    if (token.size() < kMinTokenLength || token.size() > kMaxTokenLength ||
        !Printable(token)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, "token must be ", kMinTokenLength, "..",
                       kMaxTokenLength, " printable characters"));
    }
    if (!identities.insert(identity).second)
      return absl::InvalidArgumentError(
          absl::StrCat(where, "identity '", identity, "' appears twice"));
    if (!tokens.insert(token).second)
      return absl::InvalidArgumentError(
          absl::StrCat(where, "a token appears twice"));
    if (static_cast<int>(auth.entries_.size()) >= kMaxTokens)
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": more than ", kMaxTokens, " tokens"));
    auth.entries_.push_back({identity, token});
  }
  if (auth.entries_.empty())
    return absl::InvalidArgumentError(absl::StrCat(name, ": no tokens"));
  return auth;
}

absl::StatusOr<std::string> TokenAuthenticator::Identify(
    const std::string* authorization) const {
  const absl::Status refused = absl::UnauthenticatedError(
      "a valid bearer token is required (metadata authorization: Bearer "
      "TOKEN)");
  constexpr char kScheme[] = "Bearer ";
  if (authorization == nullptr || !absl::StartsWith(*authorization, kScheme) ||
      authorization->size() > sizeof(kScheme) + kMaxTokenLength)
    return refused;
  const std::string token = authorization->substr(sizeof(kScheme) - 1);
  const std::string* identity = nullptr;
  for (const Entry& e : entries_) {
    if (SameBytes(e.token, token)) identity = &e.identity;
  }
  if (identity == nullptr) return refused;
  return *identity;
}

}  // namespace posestream::server
