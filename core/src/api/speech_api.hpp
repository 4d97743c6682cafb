// speech_api.hpp (internal to aura_api) -- what the robot said, for the dashboard's play
// control (docs/api.md, "The robot's speech"):
//   GET /api/speech           {"total": n, "speech": [{"id", "text", "kind", "t", "duration_s",
//                             "url": "/api/speech/<id>.wav"}, ...]}, the last
//                             RuntimeControl::kMaxSpeechClips lines, oldest first;
//   GET /api/speech/<id>.wav  that line's audio (audio/wav, mono S16), or 404 not_found once
//                             it is no longer kept (or was never said).
// Lines come from RuntimeControl::publish_speech, so only a run with a voice (docs/voice.md)
// has any.
#pragma once

#include <optional>
#include <string_view>

#include "aura/api/api.hpp"
#include "aura/runtime/runtime_control.hpp"

namespace aura::api {

// The answer when `path` is one of the speech endpoints; nullopt for any other path.
std::optional<Reply> speech_reply(std::string_view path, const runtime::RuntimeControl& control);

}  // namespace aura::api
