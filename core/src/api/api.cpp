#include "aura/api/api.hpp"

#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "aura/api/assets.hpp"
#include "aura/api/server.hpp"
#include "aura/json/parse.hpp"
#include "aura/api/http_text.hpp"
#include "robot_api.hpp"
#include "teleop_api.hpp"
#include "speech_api.hpp"

namespace aura::api {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxUtteranceChars = 2000;
constexpr std::size_t kMaxReasonChars = 500;

// JSON text; invalid UTF-8 (say, from a percent-decoded path) becomes U+FFFD, never a throw.
std::string text_of(const json& value) { return value.dump(-1, ' ', false, json::error_handler_t::replace); }

Reply json_reply(const json& body, unsigned status = 200) {
  Reply r;
  r.status = status;
  r.body = text_of(body);
  return r;
}

// Reads that need no token: the liveness probe and the dashboard's own files (no run data).
bool open_read(std::string_view path) { return path == "/api/health" || path.rfind("/api/", 0) != 0; }

// The request body as a JSON object; an empty body is {}. Errors become 400 / 415 replies.
std::variant<json, Reply> body_object(const Request& request) {
  if (request.body.empty()) return json::object();
  // media types are case-insensitive (RFC 9110, 8.3.1)
  const std::string_view type = trim(request.content_type.substr(0, request.content_type.find(';')));
  if (!iequals(type, "application/json"))
    return error_reply(415, "unsupported_media_type",
                       "the body must be JSON: found Content-Type \"" + std::string(request.content_type) +
                           "\", expected application/json");
  std::vector<Diagnostic> problems;
  auto parsed = aura::json::parse_text(request.body, "the request body", problems);  // also catches "1e999"
  if (!parsed) return error_reply(400, "malformed_json", problems.front().to_string());
  json body = std::move(*parsed);
  if (!body.is_object())
    return error_reply(400, "malformed_body", std::string("the body must be a JSON object, found ") + body.type_name());
  return body;
}

// A parameter the skill does not declare in parameter_kinds (what a caller may set) is
// refused, naming the ones it takes.
std::optional<Reply> unknown_parameter(const task::Skill& skill, const json& parameters) {
  for (const auto& [key, value] : parameters.items()) {
    if (skill.parameter_kinds.contains(key)) continue;
    std::string takes;
    for (const auto& [name, kind] : skill.parameter_kinds)
      takes += (takes.empty() ? "" : ", ") + name + " (" + task::to_string(kind) + ")";
    return error_reply(400, "malformed_body", "unknown parameter \"" + key + "\" for skill '" + skill.id +
                                                  "'; it takes " + (takes.empty() ? "none" : takes));
  }
  return std::nullopt;
}

const json& member(const json& object, const char* key) {
  static const json kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

// An execute body's "force" and "reason": the reason when forced, nullopt when not, or the
// 400 / 413 reply. A forced request needs a reason of printable text (it goes to the log).
std::variant<std::optional<std::string>, Reply> force_of(const json& body) {
  const json& force = member(body, "force");
  const json& reason = member(body, "reason");
  if (!force.is_null() && !force.is_boolean())
    return error_reply(400, "malformed_body", "\"force\" must be true or false, found " + text_of(force));
  if (!force.is_boolean() || !force.get<bool>()) {
    if (!reason.is_null())
      return error_reply(400, "malformed_body", "\"reason\" is read only with \"force\": true (it says why the gates are skipped)");
    return std::optional<std::string>();
  }
  if (!reason.is_string() || trim(reason.get_ref<const std::string&>()).empty())
    return error_reply(400, "malformed_body",
                       "\"force\": true needs a non-empty \"reason\" string (it is logged and recorded in the decision), found " +
                           (reason.is_null() ? std::string("none") : text_of(reason)));
  const std::string& text = reason.get_ref<const std::string&>();
  if (text.size() > kMaxReasonChars)
    return error_reply(413, "payload_too_large", "\"reason\" is " + std::to_string(text.size()) + " bytes; at most " +
                                                     std::to_string(kMaxReasonChars) + " are accepted");
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return error_reply(400, "malformed_body", "\"reason\" must be one line of text, found a control character");
  return std::optional<std::string>(text);
}

// The snapshot's JSON, or {} before the first one (no copy either way).
const json& snapshot_json(const std::shared_ptr<const world::Snapshot>& snapshot) {
  static const json kEmpty = json::object();
  return snapshot ? snapshot->json() : kEmpty;
}

json track_events(const std::vector<eval::Event>& events) {
  json out = json::array();
  for (const auto& e : events) out.push_back({{"skill", e.skill}, {"start", e.start}, {"end", e.end}});
  return out;
}

// The GET endpoints (/api/events is streamed by the server, the rest answered here).
constexpr std::string_view kReadEndpoints[] = {"/api/health", "/api/state",    "/api/dag",      "/api/decisions",
                                               "/api/monitors", "/api/skills", "/api/robot",    "/api/timeline",
                                               "/api/frame.jpg", "/api/events", "/api/robot/pose", "/api/speech",
                                               "/api/teleop"};

bool is_read_endpoint(std::string_view path) {
  return std::find(std::begin(kReadEndpoints), std::end(kReadEndpoints), path) != std::end(kReadEndpoints) ||
         (path.rfind("/api/", 0) != 0 && find_asset(path == "/" ? "/index.html" : path));
}

enum class PostKind { none, execute, stop, recover, utterance, monitor, session, robot_move, robot_gripper, robot_teach, teleop };

// Which action a POST path names; `parts` are its decoded segments.
PostKind post_kind(const std::vector<std::string>& parts) {
  if (parts.empty() || parts[0] != "api") return PostKind::none;
  if (parts.size() == 4 && parts[1] == "skills" && parts[3] == "execute") return PostKind::execute;
  if (parts.size() == 3 && parts[1] == "robot" && parts[2] == "stop") return PostKind::stop;
  if (parts.size() == 3 && parts[1] == "robot" && parts[2] == "recover") return PostKind::recover;
  if (parts.size() == 3 && parts[1] == "robot" && parts[2] == "move") return PostKind::robot_move;
  if (parts.size() == 3 && parts[1] == "robot" && parts[2] == "gripper") return PostKind::robot_gripper;
  if (parts.size() == 3 && parts[1] == "robot" && parts[2] == "teach") return PostKind::robot_teach;
  if (parts.size() == 2 && parts[1] == "utterance") return PostKind::utterance;
  if (parts.size() == 3 && parts[1] == "teleop" && is_teleop_post("/api/teleop/" + parts[2])) return PostKind::teleop;
  if (parts.size() == 2 && parts[1] == "session") return PostKind::session;
  if (parts.size() == 4 && parts[1] == "monitors" && (parts[3] == "enable" || parts[3] == "disable"))
    return PostKind::monitor;
  return PostKind::none;
}

Reply wrong_method(std::string_view path, std::string_view allow) {
  Reply r = error_reply(405, "method_not_allowed", std::string(path) + " takes " + std::string(allow));
  r.headers.emplace_back("Allow", std::string(allow));
  return r;
}

}  // namespace

std::optional<Reply> only_keys(const json& body, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : body.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string expected;
      for (auto a : allowed) expected += (expected.empty() ? "" : ", ") + std::string(a);
      return error_reply(400, "malformed_body", "unknown field \"" + key + "\" in the body; expected only: " +
                                                    (expected.empty() ? "nothing" : expected));
    }
  }
  return std::nullopt;
}

Reply error_reply(unsigned status, std::string_view code, std::string_view message) {
  return json_reply({{"error", {{"code", std::string(code)}, {"message", std::string(message)}}}}, status);
}

Reply command_reply(const runtime::CommandResult& result) {
  if (result.ok) {
    json body = {{"ok", true}, {"code", result.code}, {"message", result.message}};
    if (result.detail.is_object()) body.update(result.detail);
    return json_reply(body);
  }
  unsigned status = 422;
  if (result.code == "unknown_skill" || result.code == "unknown_monitor") status = 404;
  else if (result.code == "robot_busy" || result.code == "safety" || result.code == "stopped" || result.code == "refused" ||
           result.code == "recovery_refused" || result.code == "stop_latched" || result.code == "robot_unavailable" ||
           result.code == "duplicate_position" || result.code == "not_teleop" || result.code == "label_open" ||
           result.code == "no_label")
    status = 409;
  else if (result.code == "not_supported") status = 501;
  else if (result.code == "error") status = 500;
  return error_reply(status, result.code == "stopped" ? "run_ended" : result.code, result.message);
}

Api::Api(RunSources sources, std::string token)
    : sources_(std::move(sources)),
      token_(std::move(token)),
      read_secret_(generate_token()),
      started_(std::chrono::steady_clock::now()) {
  if (token_.empty()) throw std::invalid_argument("api: the bearer token must not be empty");
  task_dag_ = sources_.task.dag_json;
  task_skills_ = member(sources_.task.skills_json, "skills");
  if (!task_skills_.is_array()) task_skills_ = json::array();
  if (sources_.source.annotations) {
    try {
      ground_truth_ = std::make_shared<const eval::Annotations>(eval::load_annotations(sources_.source.annotations->string()));
    } catch (const std::exception& e) {
      ground_truth_error_ = e.what();
      spdlog::warn("api: ground truth {} not shown: {}", sources_.source.annotations->string(), e.what());
    }
  }
}

void Api::mark_ended(std::string stopped_by, std::string error, std::optional<nlohmann::json> ground_truth) {
  std::shared_ptr<const eval::Annotations> truth;
  std::string truth_error;
  if (ground_truth) {
    try {
      truth = std::make_shared<const eval::Annotations>(eval::parse_annotations(*ground_truth, "the source's ground truth"));
    } catch (const std::exception& e) {
      truth_error = e.what();
    }
  }
  std::lock_guard lock(mutex_);
  stopped_by_ = std::move(stopped_by);
  run_error_ = std::move(error);
  if (truth || !truth_error.empty()) {
    ground_truth_ = std::move(truth);
    ground_truth_error_ = std::move(truth_error);
  }
  ended_.store(true);
}

std::variant<Reply, PendingCommand> Api::handle(const Request& request) {
  const std::string_view target = request.target;
  const std::size_t q = target.find('?');
  const std::string_view path = target.substr(0, q);
  const std::string_view query = q == std::string_view::npos ? std::string_view() : target.substr(q + 1);
  if (request.method == "GET") {
    if (!open_read(path) && !read_authorized(request)) return unauthorized_reply(request.authorization);
    return get(path, query);
  }
  if (request.method == "POST") return post(path, request);
  Reply r = error_reply(405, "method_not_allowed",
                        "method " + std::string(request.method) + " is not allowed; the API takes GET and POST");
  r.headers.emplace_back("Allow", "GET, POST");
  return r;
}

Reply Api::get(std::string_view path, std::string_view query) const {
  if (path == "/api/health") return health();
  if (path == "/api/state") return state();
  if (path == "/api/dag") return dag();
  if (path == "/api/decisions") return decisions(query);
  if (path == "/api/monitors") return monitors();
  if (path == "/api/skills") return skills();
  if (path == "/api/robot") return robot();
  if (path == "/api/robot/pose") return robot_pose();
  if (path == "/api/teleop") return json_reply(teleop_state_json(snapshot_json(sources_.world.snapshot())));
  if (path == "/api/timeline") return timeline();
  if (path == "/api/frame.jpg") return frame_jpeg();
  if (auto speech = speech_reply(path, sources_.control)) return std::move(*speech);
  if (path.rfind("/api/", 0) != 0) {
    if (const Asset* asset = find_asset(path == "/" ? "/index.html" : path)) {
      Reply r;
      r.content_type = std::string(asset->content_type);
      r.body = std::string(asset->data);
      r.headers.emplace_back("Cache-Control", "no-cache");
      return r;
    }
  }
  if (post_kind(segments(path)) != PostKind::none) return wrong_method(path, "POST");
  return error_reply(404, "not_found", "no endpoint " + std::string(path) + " (see docs/api.md)");
}

std::variant<Reply, PendingCommand> Api::post(std::string_view path, const Request& request) {
  const std::vector<std::string> parts = segments(path);
  const PostKind kind = post_kind(parts);
  if (kind == PostKind::none) {
    if (is_read_endpoint(path)) return wrong_method(path, "GET");
    return error_reply(404, "not_found", "no endpoint " + std::string(path) + " (see docs/api.md)");
  }
  if (!authorized(request.authorization)) return unauthorized_reply(request.authorization);
  auto parsed = body_object(request);
  if (auto* failure = std::get_if<Reply>(&parsed)) return std::move(*failure);
  const json& body = std::get<json>(parsed);
  if (kind == PostKind::session) {
    if (auto bad = only_keys(body, {})) return *bad;
    return open_session();
  }
  if (ended()) return error_reply(409, "run_ended", "the run has ended; the API only reads now");

  runtime::Command command;
  switch (kind) {
    case PostKind::execute: {
      if (auto bad = only_keys(body, {"parameters", "force", "reason"})) return *bad;
      const std::string& id = parts[2];
      if (!sources_.task.find_skill(id)) return error_reply(404, "unknown_skill", "no skill '" + id + "' in this task");
      const json parameters = body.value("parameters", json::object());
      if (!parameters.is_object())
        return error_reply(400, "malformed_body",
                           std::string("\"parameters\" must be a JSON object, found ") + parameters.type_name());
      if (auto bad = unknown_parameter(*sources_.task.find_skill(id), parameters)) return *bad;
      auto forced = force_of(body);
      if (auto* bad = std::get_if<Reply>(&forced)) return std::move(*bad);
      command = runtime::ExecuteSkill{id, parameters, std::get<std::optional<std::string>>(forced).has_value(),
                                      std::get<std::optional<std::string>>(forced).value_or("")};
      break;
    }
    case PostKind::stop:
      // Not queued behind the cycle: the stop reaches the executor from this thread.
      if (auto bad = only_keys(body, {})) return *bad;
      return command_reply(
          sources_.control.stop_now("operator", request.via.empty() ? "POST /api/robot/stop" : std::string(request.via)));
    case PostKind::recover:
      if (auto bad = only_keys(body, {})) return *bad;
      command = runtime::RecoverRobot{};
      break;
    case PostKind::utterance: {
      if (auto bad = only_keys(body, {"text", "source"})) return *bad;
      const json& text = member(body, "text");
      if (!text.is_string() || text.get_ref<const std::string&>().empty())
        return error_reply(400, "malformed_body", std::string("\"text\" must be a non-empty string, found ") +
                                                      (text.is_null() ? "nothing" : text.dump()));
      if (text.get_ref<const std::string&>().size() > kMaxUtteranceChars)
        return error_reply(413, "payload_too_large",
                           "\"text\" is " + std::to_string(text.get_ref<const std::string&>().size()) +
                               " bytes; at most " + std::to_string(kMaxUtteranceChars) + " are accepted");
      const json& source = member(body, "source");
      if (!source.is_null() && !source.is_string())
        return error_reply(400, "malformed_body", "\"source\" must be a string, found " + source.dump());
      command = runtime::Utterance{text.get<std::string>(), source.is_string() ? source.get<std::string>() : "api"};
      break;
    }
    case PostKind::monitor:
      if (auto bad = only_keys(body, {})) return *bad;
      command = runtime::SetMonitorEnabled{parts[2], parts[3] == "enable"};
      break;
    case PostKind::robot_move:
    case PostKind::robot_gripper:
    case PostKind::robot_teach: {
      RobotBody robot = kind == PostKind::robot_move      ? move_body(body)
                        : kind == PostKind::robot_gripper ? gripper_body(body)
                                                          : teach_body(body);
      if (auto* bad = std::get_if<Reply>(&robot)) return std::move(*bad);
      command = std::get<runtime::RobotCommand>(std::move(robot));
      break;
    }
    case PostKind::teleop: {
      auto teleop = teleop_post(path, body, sources_.control, request.via.empty() ? "api" : "mqtt");
      if (auto* reply = std::get_if<Reply>(&teleop)) return std::move(*reply);
      command = std::get<runtime::Command>(std::move(teleop));
      break;
    }
    case PostKind::none:
    case PostKind::session: break;
  }
  return PendingCommand{sources_.control.submit(std::move(command))};
}

Reply Api::health() const {
  const auto snapshot = sources_.world.snapshot();
  json body = {{"ok", true},
               {"api_version", 1},
               {"task", sources_.task.name},
               {"running", !ended()},
               {"cycle", snapshot ? snapshot->cycle : 0},
               {"t", snapshot ? snapshot->t : 0.0},
               {"uptime_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()},
               {"source",
                {{"kind", sources_.source.kind},
                 {"location", sources_.source.location},
                 {"fps", sources_.source.fps},
                 {"live", sources_.source.live},
                 {"duration_s", sources_.source.duration_s ? json(*sources_.source.duration_s) : json()}}}};
  std::lock_guard lock(mutex_);
  body["stopped_by"] = stopped_by_.empty() ? json() : json(stopped_by_);
  body["error"] = run_error_;
  return json_reply(body);
}

Reply Api::state() const {
  const auto snapshot = sources_.world.snapshot();
  if (!snapshot) return error_reply(503, "no_state", "the world model has not published a snapshot yet");
  std::shared_ptr<const std::string> text;
  {
    std::lock_guard lock(mutex_);
    if (state_of_ == snapshot) text = state_text_;
  }
  if (!text) {
    text = std::make_shared<const std::string>(text_of(snapshot->json()));
    std::lock_guard lock(mutex_);
    state_of_ = snapshot;
    state_text_ = text;
  }
  Reply r;
  r.body = *text;
  return r;
}

json Api::steps_json(const json& snapshot) const { return member(snapshot, "steps"); }

Reply Api::dag() const {
  const auto snapshot = sources_.world.snapshot();
  const json steps = steps_json(snapshot_json(snapshot));
  json nodes = json::array();
  json counts = {{"pending", 0}, {"in_progress", 0}, {"completed", 0}};
  for (const auto& node : member(task_dag_, "nodes")) {
    json out = node;
    const json& status = member(steps, node.value("id", "").c_str());
    out["status"] = status.is_string() ? status : json("pending");
    const std::string s = out["status"];
    if (counts.contains(s)) counts[s] = counts[s].get<int>() + 1;
    nodes.push_back(std::move(out));
  }
  return json_reply({{"task", sources_.task.name},
                     {"start", member(task_dag_, "start")},
                     {"terminal", member(task_dag_, "terminal")},
                     {"phases", member(task_dag_, "phases")},
                     {"nodes", nodes},
                     {"counts", counts},
                     {"cycle", snapshot ? snapshot->cycle : 0}});
}

Reply Api::decisions(std::string_view query) const {
  std::uint64_t since = 0;
  if (auto value = query_value(query, "since")) {
    const auto [end, ec] = std::from_chars(value->data(), value->data() + value->size(), since);
    if (ec != std::errc() || end != value->data() + value->size() || value->empty())
      return error_reply(400, "bad_query", "since=" + std::string(*value) +
                                               ": expected a decision sequence number (a whole number >= 0)");
  }
  const auto status = sources_.control.status();
  const json& recent = member(*status, "decisions");
  const std::uint64_t total = member(*status, "decisions_total").is_number_unsigned()
                                  ? member(*status, "decisions_total").get<std::uint64_t>()
                                  : 0;
  const std::uint64_t kept = recent.is_array() ? recent.size() : 0;
  const std::uint64_t first = total - std::min(total, kept) + 1;  // seq of recent[0]
  json out = json::array();
  for (std::uint64_t i = 0; i < kept; ++i) {
    const std::uint64_t seq = first + i;
    if (seq <= since) continue;
    json row = recent[i];
    row["seq"] = seq;
    out.push_back(std::move(row));
  }
  return json_reply({{"next", total}, {"oldest", kept ? first : total + 1}, {"decisions", out}});
}

json Api::monitors_json(const json& status, const json& snapshot) const {
  json out = json::object();
  const json& results = member(snapshot, "monitors");
  for (const auto& use : sources_.task.profile.workflow.monitors) {
    json entry = {{"plugin", use.plugin}, {"configured", use.enabled}};
    const json& runner = member(member(status, "monitors"), use.name.c_str());
    entry["running"] = runner.is_object();
    if (runner.is_object()) entry.update(runner);
    const json& result = member(results, use.name.c_str());
    if (result.is_object()) {
      json last = result;
      last.erase("result");
      entry["last_result"] = last;
    } else {
      entry["last_result"] = nullptr;
    }
    out[use.name] = std::move(entry);
  }
  return out;
}

Reply Api::monitors() const {
  const auto status = sources_.control.status();
  const auto snapshot = sources_.world.snapshot();
  return json_reply({{"monitors", monitors_json(*status, snapshot_json(snapshot))}});
}

Reply Api::skills() const {
  const auto snapshot = sources_.world.snapshot();
  const json& runtime_status = member(member(snapshot_json(snapshot), "extensions"), "skills");
  json out = json::array();
  for (const auto& skill : task_skills_) {
    json entry = skill;
    const json& s = member(runtime_status, skill.value("id", "").c_str());
    entry["run_status"] = s.is_object() ? s : json{{"status", "never_run"}, {"runs", 0}};
    out.push_back(std::move(entry));
  }
  return json_reply({{"skills", out}});
}

json Api::robot_json(const json& status, const json& snapshot) const {
  json out = member(status, "robot").is_object() ? member(status, "robot") : json{{"busy", false}};
  out["agent"] = member(snapshot, "robot");
  out["status"] = member(out["agent"], "status").is_string() ? out["agent"]["status"] : json(out.value("busy", false) ? "busy" : "idle");
  out["runs"] = member(status, "runs").is_array() ? member(status, "runs") : json::array();
  // The running program, and what the skill executor last reported about the arm (joints,
  // program line, ...) in the world's extensions.robot.
  out["program"] = nullptr;
  out["report"] = nullptr;
  if (const json& skill = member(out, "skill"); skill.is_string()) {
    if (const task::Skill* s = sources_.task.find_skill(skill.get<std::string>()); s && s->program)
      out["program"] = *s->program;
  }
  if (const json& report = member(member(snapshot, "extensions"), "robot"); report.is_object()) out["report"] = report;
  return out;
}

Reply Api::robot_pose() const {
  const auto status = sources_.control.status();
  const auto snapshot = sources_.world.snapshot();
  json out = robot_pose_json(snapshot_json(snapshot), *status, sources_.task);
  out["t"] = snapshot ? json(snapshot->t) : json(nullptr);
  return json_reply(out);
}

Reply Api::robot() const {
  const auto status = sources_.control.status();
  const auto snapshot = sources_.world.snapshot();
  return json_reply(robot_json(*status, snapshot_json(snapshot)));
}

Reply Api::timeline() const {
  const auto status = sources_.control.status();
  const auto snapshot = sources_.world.snapshot();
  json predicted = json::array();
  for (const auto& run : member(*status, "runs")) predicted.push_back(run);
  const json& robot = member(*status, "robot");
  if (robot.is_object() && robot.value("busy", false))
    predicted.push_back({{"skill", robot.value("skill", "")}, {"start", robot.value("started", 0.0)}, {"end", nullptr},
                         {"state", "running"}});
  std::shared_ptr<const eval::Annotations> annotations;
  std::string truth_error;
  {
    std::lock_guard lock(mutex_);
    annotations = ground_truth_;
    truth_error = ground_truth_error_;
  }
  json truth;
  if (annotations) {
    json steps = json::array();
    for (const auto& s : annotations->steps) steps.push_back({{"step", s.step}, {"start", s.start}, {"end", s.end}});
    truth = {{"duration", annotations->duration},
             {"interventions", track_events(annotations->interventions)},
             {"steps", steps}};
  }
  return json_reply({{"t", snapshot ? snapshot->t : 0.0},
                     {"duration", sources_.source.duration_s ? json(*sources_.source.duration_s) : json()},
                     {"predicted", predicted},
                     {"ground_truth", truth},
                     {"ground_truth_error", truth_error.empty() ? json() : json(truth_error)}});
}

Reply Api::frame_jpeg() const {
  const auto frame = sources_.control.latest_frame();
  if (!frame || !frame->payload) return error_reply(404, "no_frame", "no frame has been seen yet");
  std::shared_ptr<const std::string> jpeg;
  {
    std::lock_guard lock(mutex_);
    if (jpeg_index_ == frame->index) jpeg = jpeg_;
  }
  if (!jpeg) {
    const auto& image = *std::static_pointer_cast<const cv::Mat>(frame->payload);
    std::vector<unsigned char> bytes;
    if (image.empty() || !cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 80}))
      return error_reply(500, "encode_failed", "the frame could not be encoded as JPEG");
    jpeg = std::make_shared<const std::string>(bytes.begin(), bytes.end());
    std::lock_guard lock(mutex_);
    jpeg_index_ = frame->index;
    jpeg_ = jpeg;
  }
  Reply r;
  r.content_type = "image/jpeg";
  r.body = *jpeg;
  r.headers.emplace_back("Cache-Control", "no-store");
  r.headers.emplace_back("X-Frame-Index", std::to_string(frame->index));
  r.headers.emplace_back("X-Frame-T", std::to_string(frame->t));
  return r;
}

std::string Api::stream_update() const {
  const auto status = sources_.control.status();
  const auto snapshot = sources_.world.snapshot();
  const json& snap = snapshot_json(snapshot);
  json robot = robot_json(*status, snap);
  robot.erase("runs");
  json monitors = json::object();
  const json all_monitors = monitors_json(*status, snap);
  for (const auto& [name, m] : all_monitors.items())
    monitors[name] = {{"enabled", m.value("enabled", false)}, {"degraded", m.value("degraded", false)},
                      {"running", m.value("running", false)}};
  const auto frame = sources_.control.latest_frame();
  json body = {{"cycle", snapshot ? snapshot->cycle : 0},
               {"t", snapshot ? snapshot->t : 0.0},
               {"running", !ended()},
               {"complete", member(snap, "complete")},
               {"robot", robot},
               {"steps", steps_json(snap)},
               {"monitors", monitors},
               {"runs", member(*status, "runs").is_array() ? member(*status, "runs").size() : 0},
               {"decisions_next", member(*status, "decisions_total")},
               {"speech", sources_.control.speech_total()},
               {"frame", frame ? json(frame->index) : json()}};
  return text_of(body);
}

}  // namespace aura::api
