#include "auraplug/perception/segmenter.hpp"

namespace aura::perception {

std::unique_ptr<Segmenter> make_segmenter(const PerceptionConfig& config) {
  switch (config.backend) {
    case Backend::color: return std::make_unique<ColorSegmenter>(config.color);
    case Backend::aruco: return std::make_unique<ArucoSegmenter>(config.aruco);
    case Backend::http: return std::make_unique<HttpSegmenter>(config.http);
  }
  throw std::invalid_argument("unknown perception backend");
}

}  // namespace aura::perception
