// Fuzzes the REST API's request handling (routing, auth, body parsing and checks) on the
// hand-layup task: input byte 0 picks the method and whether the token is right, the rest
// up to the first newline is the target, the remainder the body. Every answer must be a
// known status; an error must be a JSON {"error": {"code", "message"}}; a queued command
// must be one the runtime understands. Never a crash.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "aura/api/api.hpp"
#include "aura/task/loader.hpp"
#include "aura/world/task_adapter.hpp"

namespace {

struct Setup {
  aura::task::Task task = aura::task::load_task(AURA_SOURCE_DIR "/tasks/hand_layup");
  aura::world::WorldModel world{aura::world::world_spec_from_task(task)};
  aura::runtime::RuntimeControl control;
  aura::api::Api api{{control, world, task, {}}, "fuzz-token-0123456789"};
};

void check_reply(const aura::api::Reply& reply) {
  if (reply.status < 200 || reply.status > 599) __builtin_trap();
  if (reply.status < 400) return;
  const auto body = nlohmann::json::parse(reply.body, nullptr, false);
  if (body.is_discarded() || !body["error"]["code"].is_string() || !body["error"]["message"].is_string())
    __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Setup* setup = [] {
    spdlog::set_level(spdlog::level::off);
    auto* s = new Setup;
    s->world.commit_cycle(1, 0.0);
    return s;
  }();
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::size_t newline = rest.find('\n');
  const std::string_view target = rest.substr(0, newline);
  const std::string_view body = newline == std::string_view::npos ? std::string_view() : rest.substr(newline + 1);
  static const char* const kMethods[] = {"GET", "POST", "PUT", "DELETE"};
  const std::string authorization = (mode & 4) ? "Bearer fuzz-token-0123456789" : (mode & 8) ? "Bearer x" : "";
  const aura::api::Request request{kMethods[mode & 3], target, authorization,
                                   (mode & 16) ? "text/plain" : "application/json", body,
                                   (mode & 64) ? "aura_read=wrong" : "", {}};
  auto outcome = setup->api.handle(request);
  if (auto* reply = std::get_if<aura::api::Reply>(&outcome)) {
    check_reply(*reply);
  } else {
    for (auto& pending : setup->control.take()) {
      const bool known = std::visit(
          [](const auto& c) {
            using C = std::decay_t<decltype(c)>;
            if constexpr (std::is_same_v<C, aura::runtime::ExecuteSkill>) return c.parameters.is_object();
            if constexpr (std::is_same_v<C, aura::runtime::Utterance>) return !c.text.empty();
            if constexpr (std::is_same_v<C, aura::runtime::Teleop>)
              return c.kind != aura::runtime::Teleop::Kind::label_start || !c.skill.empty();
            return true;
          },
          pending.command);
      if (!known) __builtin_trap();
      pending.promise.set_value({(mode & 32) != 0, (mode & 32) ? "ok" : "robot_busy", "fuzz"});
    }
    check_reply(aura::api::command_reply(std::get<aura::api::PendingCommand>(outcome).result.get()));
  }
  return 0;
}
