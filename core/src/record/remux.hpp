// remux.hpp (private to aura_record) -- a finished recording's Matroska file rewritten as
// MP4 without re-encoding (libavformat stream copy).
//
// The video track writes <stream>.mkv while it records: Matroska needs no index at the end,
// so a process killed mid-recording leaves a file FFmpeg (and --source DIR) reads up to the
// last block that reached the disk. When the track closes, remux_to_mp4() writes the MP4
// episodes carry, with the nominal frame rate as its time base (frame k at k / fps exactly),
// and the caller removes the .mkv once that worked.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace aura::record {

// nullopt on success, else why (`mp4` may then be partial; `mkv` is left as it is).
std::optional<std::string> remux_to_mp4(const std::filesystem::path& mkv, const std::filesystem::path& mp4, double fps);

}  // namespace aura::record
