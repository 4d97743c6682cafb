#include "dialogue.hpp"

#include <spdlog/spdlog.h>

#include "skill_ledger.hpp"

namespace aura::runtime {

bool Dialogue::ask(const std::string& question, double t) {
  if (open_ && question == question_) return false;
  open_ = true;
  question_ = question;
  asked_t_ = t;
  apply_runtime_patch(world_, outputs_,
                      {{"extensions", {{"dialogue", {{"open", true}, {"question", question}, {"asked_t", t},
                                                     {"deadline_t", t + config_.timeout_s}}}}}},
                      t);
  return true;
}

void Dialogue::decided(const decision::Decision& d, double t) {
  if (!open_) return;
  const auto source = d.extra.find("source");
  if (source == d.extra.end() || !source->is_string() || source->get<std::string>().rfind("dialogue", 0) != 0) return;
  nlohmann::json extra = {{"answer", d.message.value_or(std::string())}};
  if (d.type == decision::DecisionType::execute_action) extra["skill"] = d.skill();
  spdlog::info("dialogue: \"{}\" answered with \"{}\"{}", question_, extra["answer"].get<std::string>(),
               extra.contains("skill") ? " -> " + d.skill() : std::string());
  close("answered", t, std::move(extra));
}

std::optional<std::string> Dialogue::expire(double t) {
  if (!open_ || t < asked_t_ + config_.timeout_s - 1e-9) return std::nullopt;
  spdlog::warn("dialogue: no answer to \"{}\" within {:.1f} s; default: {}", question_, config_.timeout_s,
               config_.on_timeout);
  close("timeout", t, {{"default", config_.on_timeout}});
  if (config_.on_timeout == "wait") return std::nullopt;
  return config_.on_timeout;
}

void Dialogue::close(const char* outcome, double t, nlohmann::json extra) {
  open_ = false;
  nlohmann::json state = {{"open", false}, {"question", question_}, {"asked_t", asked_t_}, {"outcome", outcome},
                          {"closed_t", t}, {"deadline_t", nullptr}};
  state.update(extra);
  nlohmann::json event = {{"type", std::string("dialogue_") + outcome}, {"question", question_}};
  event.update(extra);
  apply_runtime_patch(world_, outputs_,
                      {{"extensions", {{"dialogue", std::move(state)}}}, {"events", nlohmann::json::array({std::move(event)})}},
                      t);
}

}  // namespace aura::runtime
