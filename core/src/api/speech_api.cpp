#include "speech_api.hpp"

#include <charconv>
#include <string>

namespace aura::api {

namespace {

using nlohmann::json;

constexpr std::string_view kList = "/api/speech";
constexpr std::string_view kClipPrefix = "/api/speech/";
constexpr std::string_view kClipSuffix = ".wav";

std::string clip_url(std::uint64_t id) { return std::string(kClipPrefix) + std::to_string(id) + std::string(kClipSuffix); }

Reply list(const runtime::RuntimeControl& control) {
  json lines = json::array();
  for (const auto& clip : control.speech())
    lines.push_back({{"id", clip.id},
                     {"text", clip.text},
                     {"kind", clip.kind},
                     {"t", clip.t},
                     {"duration_s", clip.duration_s},
                     {"url", clip_url(clip.id)}});
  Reply r;
  r.body = json{{"total", control.speech_total()}, {"speech", lines}}.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

// "/api/speech/<id>.wav" -> id; nullopt for anything else.
std::optional<std::uint64_t> clip_id(std::string_view path) {
  if (path.size() <= kClipPrefix.size() + kClipSuffix.size() || path.substr(0, kClipPrefix.size()) != kClipPrefix ||
      path.substr(path.size() - kClipSuffix.size()) != kClipSuffix)
    return std::nullopt;
  const std::string_view digits = path.substr(kClipPrefix.size(), path.size() - kClipPrefix.size() - kClipSuffix.size());
  std::uint64_t id = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return id;
}

}  // namespace

std::optional<Reply> speech_reply(std::string_view path, const runtime::RuntimeControl& control) {
  if (path == kList) return list(control);
  if (path.substr(0, kClipPrefix.size()) != kClipPrefix) return std::nullopt;
  const auto id = clip_id(path);
  if (id) {
    for (const auto& clip : control.speech()) {
      if (clip.id != *id || !clip.wav) continue;
      Reply r;
      r.content_type = "audio/wav";
      r.body = *clip.wav;
      r.headers.emplace_back("Cache-Control", "private, max-age=3600");  // a line's audio never changes
      return r;
    }
  }
  return error_reply(404, "not_found",
                     "no speech " + std::string(path.substr(kClipPrefix.size())) + ": GET /api/speech lists the last " +
                         std::to_string(runtime::RuntimeControl::kMaxSpeechClips) + " lines the robot said");
}

}  // namespace aura::api
