#include "aura/twin/source.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace aura::twin {

namespace {

[[noreturn]] void bad(const std::string& spec, const std::string& what) {
  throw std::runtime_error("--source " + spec + ": " + what +
                           " (expected twin[:seed=N,fps=F,size=WxH,robot=follow|expert|none,script=FILE])");
}

}  // namespace

TwinSpec parse_twin_spec(const std::string& spec) {
  TwinSpec out;
  if (spec == "twin") return out;
  if (spec.rfind("twin:", 0) != 0) bad(spec, "not a twin spec");
  std::string rest = spec.substr(5);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string::npos) bad(spec, "\"" + item + "\" is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    char tail = 0;
    if (key == "seed") {
      unsigned long long seed = 0;
      if (std::sscanf(value.c_str(), "%llu%c", &seed, &tail) != 1 || value.empty() || value[0] == '-')
        bad(spec, "seed=" + value + " is not a non-negative integer");
      out.options.seed = seed;
    } else if (key == "fps") {
      double fps = 0;
      if (std::sscanf(value.c_str(), "%lf%c", &fps, &tail) != 1 || !(fps > 0 && fps <= 120))
        bad(spec, "fps=" + value + " is not a rate in (0, 120]");
      out.options.fps = fps;
    } else if (key == "size") {
      int w = 0, h = 0;
      if (std::sscanf(value.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 32 || h < 32 || w > 4096 || h > 4096)
        bad(spec, "size=" + value + " is not WxH with 32 <= W, H <= 4096");
      out.options.width = w;
      out.options.height = h;
    } else if (key == "robot") {
      if (value == "follow") out.options.robot = RobotMode::follow;
      else if (value == "expert") out.options.robot = RobotMode::expert;
      else if (value == "none") out.options.robot = RobotMode::none;
      else bad(spec, "robot=" + value + " is not follow, expert or none");
    } else if (key == "script") {
      if (value.empty()) bad(spec, "script= names no file");
      out.script = value;
    } else {
      bad(spec, "unknown key \"" + key + "\"");
    }
  }
  return out;
}

TwinSource::TwinSource(const task::Task& task, Script script, TwinOptions options, std::string location)
    : twin_(task, std::move(script), options), renderer_(twin_.script(), twin_.render_config()) {
  if (options.robot == RobotMode::expert) person_.emplace(task, twin_.script());
  info_.kind = "twin";
  info_.location = std::move(location);
  info_.fps = twin_.fps();
  // Ground truth (step_state) and the simulator's sensor streams reach the world model only
  // as the evidence the replay and sim_poses monitors make of them.
  info_.monitor_only_events = {"step_state", "object_poses", "object_attributes", "human_keypoints"};
}

std::optional<source::FrameSet> TwinSource::next() {
  if (twin_.finished()) return std::nullopt;
  source::FrameSet set;
  auto events = twin_.advance();
  set.index = twin_.ticks() - 1;
  set.t_ns = static_cast<std::int64_t>(std::llround(twin_.t() * 1e9));
  source::StreamFrame frame;
  frame.stream = "workspace";
  frame.sequence = set.index;
  renderer_.render(twin_.scene(), frame.image);
  set.frames.push_back(std::move(frame));
  if (person_) {
    std::vector<nlohmann::json> kept;
    for (const auto& e : events)
      if (auto f = person_->filter(e)) kept.push_back(std::move(*f));
    events = std::move(kept);
  }
  set.events = std::move(events);
  return set;
}

void TwinSource::observe(const source::RobotObservation& o) {
  if (o.run != 0 && o.run != mirrored_run_) twin_.robot_started(o.skill, o.parameters, o.start_t);
  if (o.run == 0 && mirrored_run_ != 0 && o.last_state != "succeeded") twin_.robot_stopped(o.t);
  mirrored_run_ = o.run;
}

std::unique_ptr<source::FrameSource> open_twin_source(const std::string& spec, const task::Task* task) {
  if (!task) throw std::runtime_error("--source " + spec + ": the twin needs the task it renders");
  TwinSpec parsed = parse_twin_spec(spec);
  Script script = load_script(*task, parsed.script);
  return std::make_unique<TwinSource>(*task, std::move(script), parsed.options, spec);
}

void register_twin_sources(source::SourceRegistry& registry) {
  registry.add("twin", [](const std::string& spec, const source::SourceOptions& options) {
    return open_twin_source(spec, options.task);
  });
}

}  // namespace aura::twin
