// aura/source/registry.hpp -- which source kind a --source spec opens.
//
// A SourceRegistry maps schemes to factories: the spec "NAME" or "NAME:rest" opens through
// the factory registered for NAME; any other spec is a path (episode folder, image folder or
// video file; media.cpp). The media kinds (camera, pattern, the paths) are this area's own
// (register_media_sources); areas above it register theirs explicitly, from the composition
// root (e.g. aura::twin::register_twin_sources), never from static initializers (a static
// library's self-registering globals are dropped by the linker when nothing references them).
//
// THREAD: add() and open() may be called from any thread (a mutex guards the table); a
// factory runs on the caller's thread, outside the lock.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "aura/source/frame_source.hpp"

namespace aura::source {

// Opens one spec of its scheme (the whole spec, scheme included). Throws std::runtime_error
// (or DiagnosticError) naming the spec and what is wrong.
using SourceFactory = std::function<std::unique_ptr<FrameSource>(const std::string& spec, const SourceOptions& options)>;

class SourceRegistry {
 public:
  // Registers `scheme` (non-empty, no ':'). Throws std::invalid_argument when the scheme is
  // malformed or already registered: two kinds behind one name is a wiring error.
  void add(const std::string& scheme, SourceFactory factory);
  bool has(const std::string& scheme) const;
  std::vector<std::string> schemes() const;  // sorted

  // Opens `spec` (see above). Throws what the factory throws, or std::runtime_error.
  std::unique_ptr<FrameSource> open(const std::string& spec, const SourceOptions& options) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, SourceFactory> factories_;
};

// Registers "camera" and "pattern" (the path kinds need no scheme).
void register_media_sources(SourceRegistry& registry);

// The process's registry, which open_source() reads: the media kinds, plus what the
// composition root registered (aura::host::register_sources).
SourceRegistry& process_registry();

// A path spec: a directory holding workspace.* (episode), a directory of images, or a video
// file (media.cpp).
std::unique_ptr<FrameSource> open_path(const std::string& spec, const SourceOptions& options);

}  // namespace aura::source
