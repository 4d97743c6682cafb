#include "auraplug/sound/endpoint.hpp"

#include <algorithm>
#include <cmath>

namespace aura::sound {
namespace {

std::size_t frames_in(double seconds) {
  return static_cast<std::size_t>(std::lround(std::max(0.0, seconds) * 16000.0 / static_cast<double>(Endpointer::kFrame)));
}

}  // namespace

Endpointer::Endpointer(EndpointConfig config) : config_(config) {}

double Endpointer::dbfs(const std::int16_t* samples, std::size_t count) {
  if (count == 0) return -100.0;
  double sum = 0;
  for (std::size_t i = 0; i < count; ++i) sum += static_cast<double>(samples[i]) * samples[i];
  const double rms = std::sqrt(sum / static_cast<double>(count));
  return rms < 1e-9 ? -100.0 : std::max(-100.0, 20.0 * std::log10(rms / 32768.0));
}

std::vector<std::vector<std::int16_t>> Endpointer::push(const std::int16_t* samples, std::size_t count) {
  std::vector<std::vector<std::int16_t>> out;
  std::size_t at = 0;
  if (!partial_.empty()) {
    const std::size_t take = std::min(count, kFrame - partial_.size());
    partial_.insert(partial_.end(), samples, samples + take);
    at = take;
    if (partial_.size() < kFrame) return out;
    if (auto u = frame(partial_.data())) out.push_back(std::move(*u));
    partial_.clear();
  }
  for (; at + kFrame <= count; at += kFrame)
    if (auto u = frame(samples + at)) out.push_back(std::move(*u));
  partial_.assign(samples + at, samples + count);
  return out;
}

std::optional<std::vector<std::int16_t>> Endpointer::frame(const std::int16_t* f) {
  const bool loud = dbfs(f, kFrame) >= config_.threshold_dbfs;
  if (!in_speech_) {
    if (!loud) {
      pre_roll_.emplace_back(f, f + kFrame);
      while (pre_roll_.size() > frames_in(config_.pre_roll_s)) pre_roll_.pop_front();
      return std::nullopt;
    }
    in_speech_ = true;
    speech_.clear();
    for (const auto& p : pre_roll_) speech_.insert(speech_.end(), p.begin(), p.end());
    pre_roll_.clear();
    voiced_frames_ = 0;
    silent_run_ = 0;
  }
  speech_.insert(speech_.end(), f, f + kFrame);
  if (loud) {
    ++voiced_frames_;
    silent_run_ = 0;
  } else {
    ++silent_run_;
  }
  if (silent_run_ >= std::max<std::size_t>(1, frames_in(config_.trailing_silence_s)) ||
      speech_.size() >= frames_in(config_.max_utterance_s) * kFrame)
    return cut();
  return std::nullopt;
}

std::optional<std::vector<std::int16_t>> Endpointer::cut() {
  in_speech_ = false;
  std::optional<std::vector<std::int16_t>> out;
  if (voiced_frames_ >= std::max<std::size_t>(1, frames_in(config_.min_speech_s))) out = std::move(speech_);
  speech_.clear();
  voiced_frames_ = 0;
  silent_run_ = 0;
  return out;
}

std::optional<std::vector<std::int16_t>> Endpointer::finish() {
  partial_.clear();
  if (!in_speech_) return std::nullopt;
  return cut();
}

}  // namespace aura::sound
