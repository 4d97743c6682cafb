// aura/api/api.hpp -- what the REST API answers, apart from the transport (server.hpp).
//
// An Api reads one run: the runtime's published status and latest frame (RuntimeControl),
// the world model's published snapshots, the task, and the source's ground truth. It only
// reads immutable shared snapshots and serializes them on demand (the text of the newest
// world snapshot is memoized), so nothing it does runs on, or waits for, the cycle's
// thread. Mutations are queued on RuntimeControl; handle() then returns the pending
// command, whose result the caller turns into a reply with command_reply().
// Every error reply is {"error": {"code": "...", "message": "..."}} (docs/api.md).
// THREAD: every member is safe from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <future>
#include <memory>
#include <mutex>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/eval/track.hpp"
#include "aura/runtime/runtime_control.hpp"
#include "aura/source/frame_source.hpp"
#include "aura/task/task.hpp"
#include "aura/world/world_model.hpp"

namespace aura::api {

// The run the API serves; every referent outlives the Api.
struct RunSources {
  runtime::RuntimeControl& control;
  const world::WorldModel& world;
  const task::Task& task;
  source::SourceInfo source;
};

struct Reply {
  unsigned status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // extra response headers
};

// A mutation queued for the cycle; `result` is fulfilled at the start of its next cycle.
struct PendingCommand {
  std::future<runtime::CommandResult> result;
};

struct Request {
  std::string_view method;         // "GET", "POST", ...
  std::string_view target;         // path and query, e.g. "/api/decisions?since=4"
  std::string_view authorization;  // the Authorization header ("" when absent)
  std::string_view content_type;   // the Content-Type header ("" when absent)
  std::string_view body;
  std::string_view cookie;  // the Cookie header ("" when absent): the dashboard's read session
  // How the request came, for the record of what it did (a stop's reason): "" for HTTP,
  // "MQTT <topic>" for the MQTT command bridge (aura/host/mqtt_commands.hpp).
  std::string_view via;
};

// The cookie that authorizes reads for a browser (set by POST /api/session).
inline constexpr std::string_view kReadCookie = "aura_read";

// The JSON error body and reply.
Reply error_reply(unsigned status, std::string_view code, std::string_view message);
// 400 malformed_body naming the first key of `body` not in `allowed` and the ones allowed.
std::optional<Reply> only_keys(const nlohmann::json& body, std::initializer_list<std::string_view> allowed);
// 401 with WWW-Authenticate; the message says whether the header was missing or wrong.
Reply unauthorized_reply(std::string_view authorization);
// A queued command's outcome: 200 when ok, else 404 / 409 / 422 / 500 by its code.
Reply command_reply(const runtime::CommandResult& result);

class Api {
 public:
  // `token`: the bearer token every request but GET /api/health and the dashboard's static
  // files must carry (non-empty). Reads also take the read-session cookie (kReadCookie),
  // a separate random secret that authorizes reads only.
  Api(RunSources sources, std::string token);

  std::variant<Reply, PendingCommand> handle(const Request& request);

  // The payload of one live update (event "update" on /api/events): cycle, time, run
  // state, robot, step statuses, monitor health and the decision cursor. Small, so a
  // client polls the endpoints it shows only when a field it cares about moved.
  std::string stream_update() const;

  // The run has ended: reads keep working (the last state stays), mutations answer 409.
  // `ground_truth`: annotations the source made itself (the twin's expert track,
  // RunResult::ground_truth), shown by /api/timeline from then on.
  void mark_ended(std::string stopped_by, std::string error, std::optional<nlohmann::json> ground_truth = {});
  bool ended() const { return ended_.load(); }

  const std::string& token() const { return token_; }

  // "Bearer <token>" (the scheme in any case, RFC 7235) with the right token.
  bool authorized(std::string_view authorization) const;
  // May this request read? The bearer token, or the read-session cookie.
  bool read_authorized(const Request& request) const;

 private:
  Reply get(std::string_view path, std::string_view query) const;
  std::variant<Reply, PendingCommand> post(std::string_view path, const Request& request);
  Reply open_session() const;

  Reply health() const;
  Reply state() const;
  Reply dag() const;
  Reply decisions(std::string_view query) const;
  Reply monitors() const;
  Reply skills() const;
  Reply robot() const;
  Reply robot_pose() const;  // GET /api/robot/pose (robot_api.hpp)
  Reply timeline() const;
  Reply frame_jpeg() const;

  nlohmann::json robot_json(const nlohmann::json& status, const nlohmann::json& snapshot) const;
  nlohmann::json monitors_json(const nlohmann::json& status, const nlohmann::json& snapshot) const;
  nlohmann::json steps_json(const nlohmann::json& snapshot) const;

  RunSources sources_;
  std::string token_;
  std::string read_secret_;  // the read-session cookie's value
  std::chrono::steady_clock::time_point started_;
  nlohmann::json task_dag_;      // the task's DAG file, as loaded
  nlohmann::json task_skills_;   // robot_skills.json "skills"
  std::atomic<bool> ended_{false};
  mutable std::mutex mutex_;  // guards the members below
  std::string stopped_by_, run_error_;
  std::shared_ptr<const eval::Annotations> ground_truth_;
  std::string ground_truth_error_;
  mutable std::shared_ptr<const world::Snapshot> state_of_;  // memo: the snapshot state_text_ is of
  mutable std::shared_ptr<const std::string> state_text_;
  mutable std::uint64_t jpeg_index_ = ~0ull;  // memo: the frame jpeg_ encodes
  mutable std::shared_ptr<const std::string> jpeg_;
};

}  // namespace aura::api
