// The API's authorization: the bearer token (mutations and reads) and the read-session
// cookie a browser gets from POST /api/session (reads only). docs/api.md, "Security model".
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/api/http_text.hpp"

namespace aura::api {

namespace {

// Constant-time comparison (for equal lengths; the length is no secret), so the token
// cannot be found a byte at a time by timing.
bool same_secret(std::string_view given, std::string_view secret) {
  if (given.size() != secret.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < given.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ secret[i]);
  return diff == 0;
}

// The value of cookie `name` in a Cookie header ("a=1; b=2"); nullopt when absent.
std::optional<std::string_view> cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const std::size_t semi = std::min(header.find(';'), header.size());
    const std::string_view pair = trim(header.substr(0, semi));
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == name) return pair.substr(eq + 1);
    header.remove_prefix(std::min(semi + 1, header.size()));
  }
  return std::nullopt;
}

}  // namespace

bool Api::authorized(std::string_view authorization) const {
  // credentials = auth-scheme 1*SP token68; the scheme is case-insensitive (RFC 7235, 2.1)
  constexpr std::string_view kScheme = "bearer";
  if (authorization.size() <= kScheme.size() || !iequals(authorization.substr(0, kScheme.size()), kScheme) ||
      authorization[kScheme.size()] != ' ')
    return false;
  std::string_view credentials = authorization.substr(kScheme.size());
  while (!credentials.empty() && credentials.front() == ' ') credentials.remove_prefix(1);
  return same_secret(credentials, token_);
}

bool Api::read_authorized(const Request& request) const {
  if (authorized(request.authorization)) return true;
  const auto cookie = cookie_value(request.cookie, kReadCookie);
  return cookie && same_secret(*cookie, read_secret_);
}

Reply unauthorized_reply(std::string_view authorization) {
  Reply r = error_reply(401, "unauthorized",
                        authorization.empty()
                            ? "this endpoint needs the header \"Authorization: Bearer <token>\" (the token aura-host "
                              "printed at start, or the value of --http-token-env)"
                            : "the bearer token is wrong");
  r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"aura\"");
  return r;
}

// POST /api/session: the read-session cookie for a browser, whose EventSource and <img>
// cannot send an Authorization header. HttpOnly (no script reads it), SameSite=Strict (no
// other site's page sends it), Path=/api; it authorizes reads only, never a mutation, so a
// page of another local port (cookies are not scoped by port) cannot act with it.
Reply Api::open_session() const {
  Reply r;
  r.body = nlohmann::json{{"ok", true}, {"code", "ok"}, {"message", "read session opened"}}.dump();
  r.headers.emplace_back("Set-Cookie", std::string(kReadCookie) + "=" + read_secret_ +
                                           "; Path=/api; HttpOnly; SameSite=Strict");
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

}  // namespace aura::api
