#include "aura/twin/twin.hpp"

#include "human_keypoints.hpp"
#include "twin_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <set>

namespace aura::twin {

using namespace detail;

struct Twin::Impl {
  const task::Task& task;
  Script script;
  TwinOptions options;
  RenderConfig render;
  TwinRobot robot;
  SceneState scene;
  std::map<std::string, task::StepStatus> status;
  std::map<std::string, double> started, ended;
  std::map<std::string, double> durations;  // per human step, jitter drawn from the seed
  nlohmann::json state = nlohmann::json::object();
  // The object attributes the script changes (object -> attribute -> value), from the
  // initial scene; what object_attributes events report.
  nlohmann::json attributes = nlohmann::json::object();
  std::vector<std::string> order;
  std::optional<CurrentActivity> current;
  std::optional<WaitingFetch> waiting;
  std::optional<AwaitingArrivals> awaiting;
  std::map<std::string, double> robot_step_ready;  // robot step -> when it became ready
  std::optional<double> done_at;
  std::uint64_t ticks = 0;
  double now = 0.0;
  double last_progress = 0.0;  // when a step last changed status (the stall check)
  bool gripper_was_closed = false;
  std::optional<std::string> held;  // object in the gripper
  std::vector<nlohmann::json> events;
  nlohmann::json keyframes = nlohmann::json::array();
  nlohmann::json last_state;
  std::map<std::string, task::StepStatus> last_status;
  std::vector<DueIntervention> pending;
  std::map<std::size_t, bool> intervention_scheduled;
  std::map<std::size_t, double> intervention_anchor;  // follow/none: when each one was due
  std::vector<bool> initiative_due;                   // drawn from the seed
  std::set<std::string> succeeded;                    // skills the robot completed (ahead of their step, too)
  nlohmann::json expert_runs = nlohmann::json::array();  // expert mode: what the robot did

  std::optional<ExpertSkillRun> expert_running;
  std::optional<HumanKeypoints> keypoints;  // the script's "keypoints" option

  Impl(const task::Task& t, Script s, TwinOptions o)
      : task(t), script(std::move(s)), options(o), render(scaled_render(script.render, options)), robot(t) {
    if (script.keypoints) keypoints.emplace(*script.keypoints, script.human);
    std::mt19937_64 rng(options.seed.value_or(script.seed));
    order = task.dag.topological_order();
    for (const auto& id : order) {
      status[id] = task::StepStatus::pending;
      if (const StepScript* step = script.step(id)) {
        std::uniform_real_distribution<double> jitter(-step->activity.jitter_s, step->activity.jitter_s);
        const double j = step->activity.jitter_s > 0 ? jitter(rng) : 0.0;
        durations[id] = std::max(0.1, step->activity.duration_s + j);
      }
    }
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const auto& initiative : script.initiatives) initiative_due.push_back(unit(rng) < initiative.probability);
    status[task.dag.start] = task::StepStatus::completed;
    started[task.dag.start] = ended[task.dag.start] = 0.0;
    for (const auto& v : task.state.variables) state[v.name] = task::to_json(v.default_value);
    for (const auto& object : task.scene.objects) {
      const ObjectLook& look = script.objects.at(object.id);
      const auto slot = look.slots.find(object.location);
      scene.objects.push_back({object.id, slot != look.slots.end() ? slot->second : look.slots.begin()->second,
                               object.location});
    }
    scene.hands = script.human.rest;
    for (const auto& [id, step] : script.steps)
      for (const auto& [object_id, values] : step.attributes)
        for (const auto& [name, value] : values)
          attributes[object_id][name] = task::to_json(task.scene.find_object(object_id)->attributes.at(name));
  }

  ObjectState* object(const std::string& id) {
    for (auto& o : scene.objects)
      if (o.id == id) return &o;
    return nullptr;
  }
  const ObjectState* object(const std::string& id) const { return const_cast<Impl*>(this)->object(id); }

  std::string region_at(const Vec2& p) const {
    for (const auto& [id, r] : script.regions)
      if (std::abs(p[0] - r.center[0]) <= r.size[0] / 2 && std::abs(p[1] - r.center[1]) <= r.size[1] / 2) return id;
    return "unknown";
  }

  bool deps_done(const task::Node& node) const {
    return std::all_of(node.depends_on.begin(), node.depends_on.end(),
                       [&](const std::string& d) { return status.at(d) == task::StepStatus::completed; });
  }

  void set_var(const std::string& name, const nlohmann::json& value) {
    const task::Variable* v = task.state.find(name);
    if (!v) return;
    if (v->type == task::VariableType::enumeration && value.is_string() &&
        std::find(v->values.begin(), v->values.end(), value.get<std::string>()) == v->values.end())
      return;
    state[name] = value;
  }

  void derive_state() {
    std::string action = "none";
    if (current && current->kind == PersonActivity::step) action = current->step;
    for (const auto& [id, s] : status)
      if (s == task::StepStatus::in_progress && !script.step(id)->by_skill) action = id;
    set_var("current_action", action);
    std::string next = "none";
    for (const auto& id : order)
      if (status.at(id) == task::StepStatus::pending) {
        next = id;
        break;
      }
    set_var("predicted_next_action", next);
    set_var("predicted_next_action_confidence", 1.0);
    const std::string& phase_step = action != "none" ? action : next;
    if (const task::Node* n = task.dag.find(phase_step)) set_var("current_phase", n->phase);
    set_var("robot_status", robot.busy() ? "busy" : "idle");
    for (const auto& o : scene.objects) set_var(o.id + "_location", o.location);
  }

  void set_status(const std::string& id, task::StepStatus s) {
    if (status.at(id) == s) return;
    status[id] = s;
    last_progress = now;
    if (s == task::StepStatus::in_progress) started[id] = now;
    if (s == task::StepStatus::completed) {
      if (!started.count(id)) started[id] = now;
      ended[id] = now;
      for (const auto& [k, v] : script.step(id)->state.items()) set_var(k, v);
      for (const auto& [object_id, values] : script.step(id)->attributes)
        for (const auto& [name, value] : values) attributes[object_id][name] = task::to_json(value);
      if (std::all_of(task.dag.terminal.begin(), task.dag.terminal.end(),
                      [&](const std::string& t) { return status.at(t) == task::StepStatus::completed; }))
        done_at = now;
    }
    schedule_interventions(id, s);
  }

  // ---- the robot -------------------------------------------------------------------------

  // Every object the skill carries away from its initial-scene location already is where
  // the skill would put it (the human saw to it): an expert would not run it. Effects that
  // leave an object where the scene starts it (a tool put back) do not count.
  bool already_done(const std::string& skill_id) {
    const task::Skill* skill = task.find_skill(skill_id);
    if (!skill) return false;
    bool any = false;
    for (const auto& e : skill->effects) {
      const auto dot = e.field.find(".location");
      if (dot == std::string::npos || dot + 9 != e.field.size()) continue;
      const ObjectState* o = object(e.field.substr(0, dot));
      const auto* region = std::get_if<std::string>(&e.value);
      const task::Object* initial = task.scene.find_object(e.field.substr(0, dot));
      if (!o || !region || !initial || initial->location == *region) continue;
      if (o->location != *region) return false;
      any = true;
    }
    return any;
  }

  void schedule_interventions(const std::string& step, task::StepStatus s) {
    for (std::size_t i = 0; i < script.interventions.size(); ++i) {
      const auto& iv = script.interventions[i];
      if (iv.step != step || intervention_scheduled[i]) continue;
      const bool hit = (iv.at == Anchor::start && s != task::StepStatus::pending) ||
                       (iv.at == Anchor::end && s == task::StepStatus::completed);
      if (!hit) continue;
      intervention_scheduled[i] = true;
      if (options.robot == RobotMode::expert) pending.push_back({iv.skill, iv.parameters, std::max(now, now + iv.offset_s)});
      else if (!already_done(iv.skill)) intervention_anchor[i] = std::max(0.0, now + iv.offset_s);
    }
  }

  void start_expert_runs() {
    if (robot.busy()) return;
    auto due = std::find_if(pending.begin(), pending.end(), [&](const DueIntervention& p) { return p.due <= now + kEps; });
    if (due == pending.end()) return;
    const std::string skill = due->skill;
    const nlohmann::json parameters = due->parameters;
    pending.erase(due);
    if (already_done(skill)) return;  // the human saw to it
    robot.start(skill, parameters, now);
    expert_running = ExpertSkillRun{skill, parameters, now};
    on_robot_started(skill);
  }

  void on_robot_started(const std::string& skill) {
    if (keypoints) keypoints->robot_started(skill, now);
    for (const auto& id : order) {
      const StepScript* s = script.step(id);
      if (s && s->by_skill == skill && status.at(id) == task::StepStatus::pending && deps_done(*task.dag.find(id)))
        set_status(id, task::StepStatus::in_progress);
    }
  }

  void robot_tick() {
    robot.advance_to(now);
    if (auto finished = robot.take_finished()) {
      if (expert_running)
        expert_runs.push_back(intervention(expert_running->skill, expert_running->parameters, expert_running->start, now));
      expert_running.reset();
      if (finished->second) {
        succeeded.insert(finished->first);
        apply_attribute_effects(finished->first);
      }
      for (const auto& id : order) {
        const StepScript* s = script.step(id);
        if (!s || s->by_skill != finished->first) continue;
        if (finished->second && status.at(id) == task::StepStatus::in_progress) set_status(id, task::StepStatus::completed);
        else if (!finished->second && status.at(id) == task::StepStatus::in_progress) set_status(id, task::StepStatus::pending);
      }
    }
    if (options.robot == RobotMode::expert) start_expert_runs();
    const auto& st = robot.state();
    scene.joints = st.joints, scene.gripper = st.gripper, scene.planned_path = robot.planned_path();
    const Eigen::Vector3d f = robot.flange();
    const Vec2 flange{f.x(), f.y()};
    const bool closed = robot.gripper_closed();
    if (closed && !gripper_was_closed && !held) {
      ObjectState* best = nullptr;
      for (auto& o : scene.objects) {
        if (o.location == "human" || !script.objects.at(o.id).graspable || dist(o.position, flange) > kPickRadiusM)
          continue;
        if (!best || dist(o.position, flange) < dist(best->position, flange)) best = &o;
      }
      if (best) {
        held = best->id;
        best->location = "robot";
      }
    }
    if (!closed && gripper_was_closed && held) {
      ObjectState* o = object(*held);
      o->position = flange;
      o->location = region_at(flange);
      held.reset();
    }
    if (held) object(*held)->position = flange;
    gripper_was_closed = closed;
  }

  // The robot's skill succeeded: its effects on tracked attributes (kettle.lid: closed)
  // happened in the workspace too.
  void apply_attribute_effects(const std::string& skill_id) {
    const task::Skill* skill = task.find_skill(skill_id);
    if (!skill) return;
    for (const auto& e : skill->effects) {
      const auto dot = e.field.find('.');
      if (dot == std::string::npos) continue;
      const std::string object_id = e.field.substr(0, dot), name = e.field.substr(dot + 1);
      if (attributes.contains(object_id) && attributes[object_id].contains(name)) attributes[object_id][name] = task::to_json(e.value);
    }
  }

  bool robot_bringing(const std::string& object_id) const {
    if (!robot.busy()) return false;
    const task::Skill* s = task.find_skill(robot.skill());
    if (!s) return false;
    const auto brought = objects_brought(*s, script.work_region);
    return std::find(brought.begin(), brought.end(), object_id) != brought.end();
  }

  // ---- the human -------------------------------------------------------------------------

  int nearest_hand(const Vec2& p) const {
    return dist(script.human.rest[0], p) < dist(script.human.rest[1], p) ? 0 : 1;
  }

  void begin_step(const std::string& id, const Activity& activity, double duration) {
    CurrentActivity c;
    c.kind = PersonActivity::step;
    c.step = id;
    c.start = now;
    c.end = now + duration;
    for (const auto& o : activity.touch) c.touch.push_back(object(o)->position);
    for (const auto& [o, region] : activity.carry) c.carry.emplace_back(o, region);
    const Vec2 first = !c.carry.empty() ? object(c.carry.front().first)->position
                       : !c.touch.empty() ? c.touch.front() : script.human.rest[1];
    c.hand = nearest_hand(first);
    current = std::move(c);
    set_status(id, task::StepStatus::in_progress);
  }

  void begin_fetch(const std::string& step, const std::string& object_id, const MissingRule& rule) {
    CurrentActivity c;
    c.kind = PersonActivity::fetch;
    c.step = step;
    c.start = now;
    c.end = now + rule.fetch_s;
    c.carry.emplace_back(object_id, script.work_region);
    c.hand = nearest_hand(object(object_id)->position);
    take_from_gripper(object_id);
    current = std::move(c);
    waiting.reset();
  }

  // The person takes `object_id` out of the closed gripper of an idle (stopped) robot: it is
  // no longer held, so the arm does not drag it back; the gripper grasps again only after
  // it has opened.
  void take_from_gripper(const std::string& object_id) {
    if (held && *held == object_id) held.reset();
  }

  // An object in the gripper is on its way only while the robot runs a skill; a stopped
  // robot holding it hands it over (the person takes it after the missing rule's wait).
  bool robot_has_it_moving(const ObjectState& o) const { return o.location == "robot" && robot.busy(); }

  // A seeded initiative before `step`: carry its objects first.
  bool begin_initiative(const std::string& step) {
    for (std::size_t i = 0; i < script.initiatives.size(); ++i) {
      const auto& initiative = script.initiatives[i];
      if (initiative.step != step || !initiative_due[i]) continue;
      initiative_due[i] = false;
      CurrentActivity c;
      c.kind = PersonActivity::fetch;
      c.step = step;
      c.start = now;
      c.end = now + initiative.duration_s;
      for (const auto& [o, region] : initiative.carry)
        if (object(o)->location != region) c.carry.emplace_back(o, region);
      if (c.carry.empty()) continue;
      c.hand = nearest_hand(object(c.carry.front().first)->position);
      current = std::move(c);
      return true;
    }
    return false;
  }

  void finish_current() {
    for (const auto& [o, region] : current->carry) {
      ObjectState* obj = object(o);
      obj->position = script.objects.at(o).slots.at(region);
      obj->location = region;
    }
    if (current->kind == PersonActivity::step) {
      if (script.step(current->step)->done_when.empty()) set_status(current->step, task::StepStatus::completed);
      else awaiting = AwaitingArrivals{current->step, arrived(current->step), now, false};
    }
    current.reset();
  }

  // done_when: how many of the step's objects are at their region.
  std::size_t arrived(const std::string& step) {
    std::size_t n = 0;
    for (const auto& [o, region] : script.step(step)->done_when) n += object(o)->location == region ? 1 : 0;
    return n;
  }

  // A done_when step waits for its objects: completes when all are there; after
  // fallback_after_s with no arrival the person gives up waiting and carries the missing
  // ones, one after the other. True while it holds the person.
  bool await_arrangement() {
    if (!awaiting) return false;
    const StepScript& s = *script.step(awaiting->step);
    const std::size_t n = arrived(awaiting->step);
    if (n == s.done_when.size()) {
      set_status(awaiting->step, task::StepStatus::completed);
      awaiting.reset();
      return false;
    }
    if (n > awaiting->arrived) {
      awaiting->arrived = n;
      awaiting->since = now;
    }
    if (!awaiting->gave_up && (!s.fallback_after_s || now - awaiting->since + kEps < *s.fallback_after_s)) return true;
    awaiting->gave_up = true;
    for (const auto& [o, region] : s.done_when) {
      ObjectState* obj = object(o);
      if (obj->location == region || robot_has_it_moving(*obj)) continue;
      take_from_gripper(o);
      CurrentActivity c;
      c.kind = PersonActivity::fetch;
      c.step = awaiting->step;
      c.start = now;
      c.end = now + durations.at(awaiting->step);
      c.carry.emplace_back(o, region);
      c.hand = nearest_hand(obj->position);
      current = std::move(c);
      return true;
    }
    return true;
  }

  const MissingRule& missing_rule(const StepScript& s) const { return s.missing ? *s.missing : script.missing; }

  void human_tick() {
    if (current && now + kEps >= current->end) finish_current();
    if (current || await_arrangement()) return;
    for (const auto& id : order) {
      if (status.at(id) != task::StepStatus::pending || !deps_done(*task.dag.find(id))) continue;
      const StepScript& s = *script.step(id);
      if (!s.by_skill && begin_initiative(id)) return;
      if (s.by_skill) {
        if (succeeded.count(*s.by_skill)) {  // the robot did it before the step was due
          set_status(id, task::StepStatus::completed);
          continue;
        }
        if (!robot_step_ready.count(id)) robot_step_ready[id] = now;
        if (s.fallback_after_s && now - robot_step_ready[id] + kEps >= *s.fallback_after_s) {
          begin_step(id, s.activity, durations.at(id));
          return;
        }
        continue;
      }
      std::string missing;
      for (const auto& o : s.needs)
        if (object(o)->location != script.work_region) {
          missing = o;
          break;
        }
      if (missing.empty()) {
        waiting.reset();
        begin_step(id, s.activity, durations.at(id));
        return;
      }
      if (!waiting || waiting->step != id || waiting->object != missing) waiting = WaitingFetch{id, missing, now, false};
      if (robot_bringing(missing) || robot_has_it_moving(*object(missing))) {
        waiting->since = now;  // the robot is on its way: wait as long as that takes
        return;
      }
      const MissingRule& rule = missing_rule(s);
      const double waited = now - waiting->since;
      if (rule.policy == MissingPolicy::wait || waited + kEps < rule.after_s) return;
      if (rule.policy == MissingPolicy::ask && !waiting->asked) {
        std::string text = rule.ask_text;
        if (auto p = text.find("{object}"); p != std::string::npos) {
          std::string name = missing;
          std::replace(name.begin(), name.end(), '_', ' ');
          text.replace(p, 8, name);
        }
        events.push_back({{"t", now}, {"type", "utterance"}, {"text", text}, {"source", "human"}});
        waiting->asked = true;
        waiting->since = now;
        return;
      }
      begin_fetch(id, missing, rule);
      return;
    }
  }

  // object_poses for the sim_poses monitor: every object's position when any moved.
  void emit_poses_if_moved() {
    if (!script.emit_poses) return;
    nlohmann::json poses = nlohmann::json::object();
    const double flange_z = robot.flange().z();
    for (const auto& o : scene.objects)
      poses[o.id] = {{"position", {o.position[0], o.position[1], o.location == "robot" ? flange_z : 0.0}}};
    if (poses == last_poses) return;
    events.push_back({{"t", now}, {"type", "object_poses"}, {"poses", poses}});
    last_poses = std::move(poses);
  }

  // object_attributes for the sim_poses monitor: every tracked attribute when any changed.
  void emit_attributes_if_changed() {
    if (!script.emit_attributes || attributes.empty() || attributes == last_attributes) return;
    events.push_back({{"t", now}, {"type", "object_attributes"}, {"attributes", attributes}});
    last_attributes = attributes;
  }

  void emit_state_if_changed() {
    derive_state();
    if (state == last_state && status == last_status) return;
    nlohmann::json steps = nlohmann::json::object();
    for (const auto& [id, s] : status) steps[id] = task::to_string(s);
    events.push_back({{"t", now}, {"type", "step_state"}, {"steps", steps}, {"state", state}});
    nlohmann::json changed = nlohmann::json::object();
    for (const auto& [k, v] : state.items())
      if (!last_state.is_object() || !last_state.contains(k) || last_state[k] != v) changed[k] = v;
    if (!changed.empty()) keyframes.push_back({{"t", now}, {"state", changed}});
    last_state = state;
    last_status = status;
  }

  // No step changed for stall_s while the person did nothing (an activity under way ends
  // by itself): the scenario cannot finish; say where the person is stuck.
  void check_stall() const {
    if (done_at || current || now - last_progress + kEps < script.stall_s) return;
    std::string where = "no step is ready";
    if (waiting) {
      const ObjectState* o = object(waiting->object);
      where = "step '" + waiting->step + "' waits for " + waiting->object + " (at " + o->location + ")";
    } else if (awaiting) {
      where = "step '" + awaiting->step + "' waits for its done_when objects";
    } else {
      for (const auto& id : order)
        if (status.at(id) == task::StepStatus::pending && deps_done(*task.dag.find(id))) {
          const StepScript* st = script.step(id);
          where = "step '" + id + "' is ready" +
                  (st && st->by_skill ? " and waits for the robot's '" + *st->by_skill + "'" : std::string());
          break;
        }
    }
    char when[96];
    std::snprintf(when, sizeof when, "%.1f s (twin.json stall_s %.1f)", now - last_progress, script.stall_s);
    throw std::runtime_error(std::string("twin: the person made no progress for ") + when + ": " + where);
  }

  std::vector<nlohmann::json> advance() {
    now = static_cast<double>(ticks) / render.fps;
    ++ticks;
    events.clear();
    robot_tick();
    human_tick();
    check_stall();
    animate_hands(scene, script, current ? &*current : nullptr, now, carry_origin_);
    if (keypoints) events.push_back(keypoints->tick(now, scene.hands));
    emit_state_if_changed();
    emit_poses_if_moved();
    emit_attributes_if_changed();
    return std::move(events);
  }

  nlohmann::json intervention_track() {
    nlohmann::json out = nlohmann::json::array();
    if (options.robot == RobotMode::expert) {
      out = expert_runs;
      if (expert_running)
        out.push_back(intervention(expert_running->skill, expert_running->parameters, expert_running->start, now));
      return out;
    }
    for (const auto& [i, start] : intervention_anchor) {
      const auto& iv = script.interventions[i];
      out.push_back(intervention(iv.skill, iv.parameters, start, start + robot.duration_of(iv.skill, iv.parameters)));
    }
    return out;
  }

  nlohmann::json annotations() {
    nlohmann::json steps = nlohmann::json::array();
    double last_end = now;
    for (const auto& id : order) {
      if (id == task.dag.start || !started.count(id) || !ended.count(id) || ended[id] <= started[id]) continue;
      steps.push_back({{"step", id}, {"start", started[id]}, {"end", ended[id]}});
    }
    nlohmann::json interventions = intervention_track();
    for (const auto& e : interventions) last_end = std::max(last_end, e["end"].get<double>());
    const double duration = std::max(last_end, now + 1.0 / render.fps);
    return {{"duration", duration}, {"source", "workspace twin"}, {"seed", options.seed.value_or(script.seed)},
            {"interventions", interventions}, {"steps", steps}, {"state_keyframes", keyframes}};
  }

  std::map<std::string, Vec2> carry_origin_;
  nlohmann::json last_poses;
  nlohmann::json last_attributes;
};

Twin::Twin(const task::Task& task, Script script, TwinOptions options)
    : impl_(std::make_unique<Impl>(task, std::move(script), options)) {}
Twin::~Twin() = default;

std::vector<nlohmann::json> Twin::advance() { return impl_->advance(); }
double Twin::t() const { return impl_->now; }
std::uint64_t Twin::ticks() const { return impl_->ticks; }
const RenderConfig& Twin::render_config() const { return impl_->render; }
const Script& Twin::script() const { return impl_->script; }
bool Twin::finished() const { return impl_->done_at && impl_->now + kEps >= *impl_->done_at + impl_->script.tail_s; }
bool Twin::task_done() const { return impl_->done_at.has_value(); }
const SceneState& Twin::scene() const { return impl_->scene; }
const std::map<std::string, task::StepStatus>& Twin::steps() const { return impl_->status; }
const nlohmann::json& Twin::state() const { return impl_->state; }
const nlohmann::json& Twin::attributes() const { return impl_->attributes; }

void Twin::robot_started(const std::string& skill, const nlohmann::json& parameters, double t) {
  impl_->robot.start(skill, parameters, t);
  impl_->on_robot_started(skill);
}

void Twin::robot_stopped(double t) {
  impl_->robot.advance_to(t);
  impl_->robot.stop();
}

nlohmann::json Twin::annotations() const { return impl_->annotations(); }

nlohmann::json Twin::joint_sample() const {
  nlohmann::json q = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) q.push_back(impl_->scene.joints[i]);
  return {{"t", impl_->now}, {"q", q}, {"gripper", impl_->scene.gripper}};
}

}  // namespace aura::twin
