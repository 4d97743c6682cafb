// A plugin host whose model_chat goes to a real ModelService, for tests that load a plugin
// against the local OpenAI-compatible server (tests/unit/model/fake_openai_server.hpp).
// read_task is the task at `task_dir`; read_run describes an offline episode run.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "aura/model/model_service.hpp"
#include "aura/plugin/host_services.hpp"
#include "aura/task/loader.hpp"

namespace aura::test {

class ModelHost final : public plugin::DefaultHostServices {
 public:
  // `annotations` empty: the run has none (null in read_run).
  ModelHost(model::ModelService& service, const std::filesystem::path& task_dir, const std::filesystem::path& output_dir,
            const std::string& episode, const std::filesystem::path& annotations = {})
      : DefaultHostServices("{}", task::to_read_task_json(task::load_task(task_dir)).dump()), service_(service) {
    nlohmann::json source = {{"kind", "episode"}, {"location", episode}, {"annotations", nullptr}};
    if (!annotations.empty()) source["annotations"] = annotations.string();
    set_run(nlohmann::json{{"task_dir", task_dir.string()},
                           {"output_dir", output_dir.string()},
                           {"clock", "blocking"},
                           {"source", source}}
                .dump());
  }
  aura_status model_chat(const std::string& instance, std::string_view request, std::string& response) override {
    return plugin::to_aura_status(service_.model_chat(instance, request, response));
  }

 private:
  model::ModelService& service_;
};

}  // namespace aura::test
