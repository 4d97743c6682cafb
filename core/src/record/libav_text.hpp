// libav_text.hpp (private to aura_record) -- FFmpeg's text for one of its error codes.
#pragma once

extern "C" {
#include <libavutil/error.h>
}

#include <string>

namespace aura::record {

inline std::string av_text(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

}  // namespace aura::record
