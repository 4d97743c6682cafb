// The prog executor's speed and separation monitoring (separation_guard.hpp).
#include "separation_guard.hpp"

#include <cmath>

#include <aura/plugin.hpp>

namespace prog {

namespace act = aura::action;
using nlohmann::json;

namespace {

const char* link_name(act::ArmLink link) {
  static const char* names[] = {"base", "shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3", "tool"};
  return names[static_cast<std::size_t>(link)];
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (true) {
    const auto dot = path.find('.', from);
    out.push_back(path.substr(from, dot - from));
    if (dot == std::string::npos) return out;
    from = dot + 1;
  }
}

double rounded(double x) { return std::round(x * 1e4) / 1e4; }

}  // namespace

SeparationConfig read_separation(const json& b) {
  SeparationConfig c;
  c.keypoints = b.at("keypoints").get<std::string>();
  act::SeparationParams& p = c.params;
  p.human_speed_mps = b.at("human_speed_mps").get<double>();
  p.reaction_time_s = b.at("reaction_time_s").get<double>();
  p.stopping_time_s = b.at("stopping_time_s").get<double>();
  p.stopping_distance_m = b.at("stopping_distance_m").get<double>();
  p.intrusion_m = b.at("intrusion_m").get<double>();
  p.human_uncertainty_m = b.at("human_uncertainty_m").get<double>();
  p.robot_uncertainty_m = b.at("robot_uncertainty_m").get<double>();
  p.warning_margin_m = b.at("warning_margin_m").get<double>();
  p.min_speed_fraction = b.at("min_speed_fraction").get<double>();
  p.fraction_step = b.at("fraction_step").get<double>();
  p.resume_margin_m = b.at("resume_margin_m").get<double>();
  p.auto_resume = b.at("auto_resume").get<bool>();
  p.max_keypoint_age_s = b.at("max_keypoint_age_s").get<double>();
  p.when_unobserved = b.at("when_unobserved").get<std::string>() == "stop" ? act::Unobserved::stop : act::Unobserved::full_speed;
  p.tool.length = b.at("tool").at("length_m").get<double>();
  p.tool.radius = b.at("tool").at("radius_m").get<double>();
  if (p.resume_margin_m > p.warning_margin_m)
    throw aura::sdk::Error(AURA_INVALID_ARGUMENT, "prog: invalid config:\n  /separation/resume_margin_m: found " +
                                                      json(p.resume_margin_m).dump() +
                                                      ", expected at most warning_margin_m (" +
                                                      json(p.warning_margin_m).dump() + ")");
  const auto problems = act::check(p);
  if (!problems.empty()) {
    std::string m = "prog: invalid config:";
    for (const auto& problem : problems) m += "\n  /separation/" + problem;
    throw aura::sdk::Error(AURA_INVALID_ARGUMENT, m);
  }
  return c;
}

SeparationGuard::SeparationGuard(SeparationConfig config)
    : config_(std::move(config)), path_(split_path(config_.keypoints)), monitor_(config_.params) {
  points_.reserve(act::kMaxKeypoints);
}

void SeparationGuard::observe_world(const std::string& world_text) {
  if (world_text == world_text_) return;
  world_text_ = world_text;
  const json world = json::parse(world_text, nullptr, false);
  points_.clear();
  names_.clear();
  seen_t_.reset();
  try {
    read_message(world);
    problem_.clear();
  } catch (const std::invalid_argument& e) {
    points_.clear();
    names_.clear();
    seen_t_.reset();
    problem_ = e.what();
  }
}

void SeparationGuard::read_message(const json& world) {
  const json* at = &world;
  for (const auto& key : path_) {
    if (!at->is_object() || !at->contains(key)) return;  // nothing published (yet): unobserved
    at = &(*at)[key];
  }
  const json& m = *at;
  const std::string where = "separation: the keypoints at " + config_.keypoints;
  if (m.is_null()) return;
  if (!m.is_object()) throw std::invalid_argument(where + ": found " + m.type_name() + ", expected an object");
  if (!m.contains("frame") || m["frame"] != "robot_base")
    throw std::invalid_argument(where + "/frame: found " + (m.contains("frame") ? m["frame"].dump() : std::string("nothing")) +
                                ", expected \"robot_base\" (metres in the robot base frame)");
  if (!m.contains("t") || !m["t"].is_number()) throw std::invalid_argument(where + "/t: expected the time seen (seconds)");
  const json& points = m.value("points", json());
  const json& names = m.value("names", json());
  if (!points.is_array() || points.size() > act::kMaxKeypoints)
    throw std::invalid_argument(where + "/points: expected an array of at most 33 [x, y, z]");
  if (!names.is_array() || names.size() != points.size())
    throw std::invalid_argument(where + "/names: expected one name per point");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      throw std::invalid_argument(where + "/points/" + std::to_string(i) + ": found " + p.dump() + ", expected [x, y, z]");
    points_.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    names_.push_back(names[i].is_string() ? names[i].get<std::string>() : std::to_string(i));
  }
  seen_t_ = m["t"].get<double>();
}

std::optional<json> SeparationGuard::evaluate(double t, const act::RobotState& robot) {
  const act::SeparationMode before = monitor_.last().mode;
  const act::SeparationCommand& c = monitor_.update({t, points_, seen_t_, robot.joints, robot.velocities});
  if (!c.changed) return std::nullopt;
  previous_mode_ = act::to_string(before);
  json event = describe();
  event["type"] = c.mode == act::SeparationMode::protective_stop  ? "separation_stop"
                  : before == act::SeparationMode::protective_stop ? "separation_resume"
                                                                   : "separation_speed";
  event["at_s"] = t;  // the control period it was decided in (host time)
  return event;
}

json SeparationGuard::describe() const {
  const act::SeparationCommand& c = monitor_.last();
  json d = {{"mode", act::to_string(c.mode)},
            {"fraction", rounded(c.fraction)},
            {"observed", c.observed},
            {"reason", std::string(c.reason)},
            {"robot_speed_mps", rounded(c.robot_speed_mps)},
            {"protective_distance_m", rounded(c.protective_distance_m)},
            {"warning_distance_m", rounded(c.warning_distance_m)},
            {"distance_m", nullptr},
            {"keypoint", nullptr},
            {"link", nullptr}};
  if (c.closest) {
    d["distance_m"] = rounded(c.closest->distance);
    d["keypoint"] = names_.at(c.closest->keypoint);
    d["keypoint_index"] = c.closest->keypoint;
    d["link"] = link_name(c.closest->link);
  }
  d["previous_mode"] = previous_mode_;
  return d;
}

std::string SeparationGuard::take_problem() {
  if (problem_ == reported_problem_) return {};
  reported_problem_ = problem_;
  return problem_;
}

}  // namespace prog
