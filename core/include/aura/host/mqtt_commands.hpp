// aura/host/mqtt_commands.hpp -- the REST API's commands over MQTT (aura-host --mqtt-publish
// ... --mqtt-commands, docs/distributed.md "Commands over MQTT").
//
// A message on <prefix>/<cell>/api/<path> is POST /api/<path> with the message as its JSON
// body, handled by the same api::Api as the HTTP server: the same checks, codes, messages
// and the same path to the runtime (a skill trigger takes the engine's dispatch path and
// gates; a stop reaches the executor at once, on the client's thread, without waiting for
// the cycle; recorded with the reason "MQTT <topic>"). The answer is published on <prefix>/<cell>/api_reply, QoS 1, not retained:
//   {"path": "/api/robot/stop", "request_id": <the body's "request_id", when given>,
//    "status": 200, "reply": <the HTTP answer's JSON body>}
// "request_id" (any JSON value) is taken out of the body before the API sees it. The
// broker's authentication and ACL stand in for the API token: which user may publish on
// which command topic is the broker's to say (a stop panel may write only
// <prefix>/<cell>/api/robot/stop). A message delivered from the broker's retained store
// (on subscribing) is refused (409 "retained"): a command acts once, when it is sent, never
// on a later connect.
// THREAD: constructor, run_ended() and the destructor on the host's thread; messages on the
// client's network thread; queued commands are answered from a thread of the bridge's own.
#pragma once

#include <condition_variable>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "aura/api/api.hpp"
#include "aura/host/mqtt_publisher.hpp"
#include "aura/mqtt/client.hpp"
#include "aura/runtime/runtime.hpp"

namespace aura::host {

class MqttCommands {
 public:
  // Subscribes (QoS 1) to <prefix>/<cell>/api/# with its own connection to the broker of
  // `options`. Throws std::runtime_error when the client cannot be set up.
  MqttCommands(const MqttPublishOptions& options, runtime::Runtime& runtime, const task::Task& task);
  ~MqttCommands();
  MqttCommands(const MqttCommands&) = delete;
  MqttCommands& operator=(const MqttCommands&) = delete;

  // The run has ended: later commands are answered 409 "run_ended".
  void run_ended(const runtime::RunResult& result);

 private:
  struct Pending {
    std::string path;
    nlohmann::json request_id;
    std::future<runtime::CommandResult> result;
  };

  void on_message(const mqtt::Message& message);
  void answer(const std::string& path, const nlohmann::json& request_id, const api::Reply& reply);
  void answer_queued();

  std::string prefix_;  // <prefix>/<cell>/
  std::string token_;
  api::Api api_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Pending> pending_;
  bool done_ = false;
  std::thread answerer_;
  std::unique_ptr<mqtt::Client> client_;  // last: its thread calls into the members above
  mqtt::Client* publisher_ = nullptr;     // client_, set once before it starts (read by both threads)
};

}  // namespace aura::host
