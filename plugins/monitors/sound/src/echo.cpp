#include "auraplug/sound/echo.hpp"

#include <algorithm>
#include <cctype>
#include <vector>

namespace aura::sound {
namespace {

constexpr std::size_t kMinTagWords = 3;

std::vector<std::string> words(std::string_view text) {
  std::vector<std::string> out;
  std::string word;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!word.empty()) out.push_back(std::move(word)), word.clear();
  }
  if (!word.empty()) out.push_back(std::move(word));
  return out;
}

}  // namespace

void EchoFilter::robot_started(std::string text, double now) {
  std::lock_guard lock(mutex_);
  ++speaking_;
  said_.push_back({std::move(text), now});
  while (said_.size() > 32) said_.pop_front();
}

void EchoFilter::robot_ended(double now) {
  std::lock_guard lock(mutex_);
  if (speaking_ > 0) --speaking_;
  gate_until_ = now + config_.tail_s;
}

std::string EchoFilter::echo(std::string_view text, double now) {
  if (!config_.suppress) return "";
  std::lock_guard lock(mutex_);
  if (speaking_ > 0) return "heard while the robot was speaking";
  if (now < gate_until_) return "heard within " + std::to_string(config_.tail_s).substr(0, 4) + " s after the robot spoke";
  const auto heard = words(text);
  if (heard.size() < kMinTagWords) return "";  // "the hardener", "yes": answers repeat the question's words
  for (auto it = said_.rbegin(); it != said_.rend(); ++it) {
    if (now - it->t > config_.window_s) break;
    const auto spoken = words(it->text);
    if (std::search(spoken.begin(), spoken.end(), heard.begin(), heard.end()) != spoken.end())
      return "matches what the robot said: \"" + it->text + "\"";
  }
  return "";
}

}  // namespace aura::sound
