#include "aura/source/registry.hpp"

#include <stdexcept>

namespace aura::source {

void SourceRegistry::add(const std::string& scheme, SourceFactory factory) {
  if (scheme.empty() || scheme.find(':') != std::string::npos)
    throw std::invalid_argument("source scheme \"" + scheme + "\": expected a non-empty name without ':'");
  if (!factory) throw std::invalid_argument("source scheme \"" + scheme + "\": no factory");
  std::lock_guard lock(mutex_);
  if (!factories_.emplace(scheme, std::move(factory)).second)
    throw std::invalid_argument("source scheme \"" + scheme + "\" is registered twice");
}

bool SourceRegistry::has(const std::string& scheme) const {
  std::lock_guard lock(mutex_);
  return factories_.count(scheme) != 0;
}

std::vector<std::string> SourceRegistry::schemes() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [scheme, factory] : factories_) out.push_back(scheme);
  return out;
}

std::unique_ptr<FrameSource> SourceRegistry::open(const std::string& spec, const SourceOptions& options) const {
  SourceFactory factory;
  {
    std::lock_guard lock(mutex_);
    const auto it = factories_.find(spec.substr(0, spec.find(':')));
    if (it != factories_.end()) factory = it->second;
  }
  return factory ? factory(spec, options) : open_path(spec, options);
}

namespace {

struct MediaRegistry : SourceRegistry {
  MediaRegistry() { register_media_sources(*this); }
};

}  // namespace

SourceRegistry& process_registry() {
  static MediaRegistry registry;
  return registry;
}

std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options) {
  return process_registry().open(spec, options);
}

}  // namespace aura::source
