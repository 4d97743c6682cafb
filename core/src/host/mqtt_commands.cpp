#include "aura/host/mqtt_commands.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

#include "aura/api/server.hpp"

namespace aura::host {

namespace {

using nlohmann::json;

// The reply body as JSON (every API answer is JSON; anything else is kept as text).
json reply_json(const api::Reply& reply) {
  json body = json::parse(reply.body, nullptr, false);
  return body.is_discarded() ? json(reply.body) : body;
}

}  // namespace

MqttCommands::MqttCommands(const MqttPublishOptions& options, runtime::Runtime& runtime, const task::Task& task)
    : prefix_(options.prefix + "/" + options.cell + "/"),
      token_(api::generate_token()),
      api_(api::RunSources{runtime.control(), runtime.world(), task, runtime.source_info()}, token_) {
  answerer_ = std::thread([this] { answer_queued(); });
  mqtt::ClientOptions broker = options.broker;
  broker.client_id.clear();  // its own session beside the publisher's
  client_ = std::make_unique<mqtt::Client>(broker, [this](const mqtt::Message& m) { on_message(m); });
  publisher_ = client_.get();
  client_->subscribe(prefix_ + "api/#", 1);
  client_->start();
  spdlog::info("mqtt commands: POST /api/<path> as messages on {}api/<path>, answers on {}api_reply", prefix_,
               prefix_);
}

MqttCommands::~MqttCommands() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  cv_.notify_all();
  answerer_.join();  // what is still queued is answered "run_ended" while the client lives
  client_.reset();   // joins the network thread: no message arrives from here on
}

void MqttCommands::run_ended(const runtime::RunResult& result) {
  api_.mark_ended(result.stopped_by, result.error);
}

void MqttCommands::on_message(const mqtt::Message& message) {
  const std::string topic_head = prefix_ + "api/";
  if (message.topic.rfind(topic_head, 0) != 0) return;  // not ours (the subscription says it is)
  const std::string path = "/api/" + message.topic.substr(topic_head.size());
  std::string body = message.payload;
  json request_id;
  if (json parsed = json::parse(body, nullptr, false); parsed.is_object() && parsed.contains("request_id")) {
    request_id = parsed["request_id"];
    parsed.erase("request_id");
    body = parsed.dump();
  }
  if (message.retain) {
    spdlog::warn("mqtt commands: a retained message on {} refused (a command acts only when sent)", message.topic);
    answer(path, request_id,
           api::error_reply(409, "retained",
                            "a retained command is refused: a command acts once, when it is sent (publish it with "
                            "retain false)"));
    return;
  }
  const std::string authorization = "Bearer " + token_;
  const std::string via = "MQTT " + message.topic;
  api::Request request{"POST", path, authorization, "application/json", body, "", via};
  auto handled = api_.handle(request);
  if (auto* reply = std::get_if<api::Reply>(&handled)) {
    spdlog::info("mqtt commands: POST {}: {}", path, reply->status);
    answer(path, request_id, *reply);
    return;
  }
  spdlog::info("mqtt commands: POST {} queued for the cycle", path);
  {
    std::lock_guard lock(mutex_);
    pending_.push_back({path, request_id, std::move(std::get<api::PendingCommand>(handled).result)});
  }
  cv_.notify_all();
}

void MqttCommands::answer(const std::string& path, const json& request_id, const api::Reply& reply) {
  json out = {{"path", path}, {"status", reply.status}, {"reply", reply_json(reply)}};
  if (!request_id.is_null()) out["request_id"] = request_id;
  if (!publisher_->publish(prefix_ + "api_reply", out.dump(), 1, false))
    spdlog::warn("mqtt commands: the answer to POST {} was not published: {}", path, publisher_->last_error());
}

// Answers each queued command once the cycle has carried it out; at the end, what the
// cycle never took (the run ended first) is answered 409 "run_ended".
void MqttCommands::answer_queued() {
  std::unique_lock lock(mutex_);
  while (true) {
    cv_.wait_for(lock, std::chrono::milliseconds(20), [this] { return done_ || !pending_.empty(); });
    for (auto it = pending_.begin(); it != pending_.end();) {
      const bool ready = it->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
      if (!ready && !done_) {
        ++it;
        continue;
      }
      const api::Reply reply = ready ? api::command_reply(it->result.get())
                                     : api::error_reply(409, "run_ended", "the run ended before the cycle took the command");
      Pending done = std::move(*it);
      it = pending_.erase(it);
      lock.unlock();
      answer(done.path, done.request_id, reply);
      lock.lock();
    }
    if (done_ && pending_.empty()) return;
  }
}

}  // namespace aura::host
