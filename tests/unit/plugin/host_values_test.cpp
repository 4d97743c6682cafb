// aura_host_api.get_string / get_number / get_bool (ABI 1.4), the host side: values from
// the config, schema defaults for what it leaves out, the task and run documents, and a
// status (never a throw) for every way a read can fail.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include "aura/plugin/host_values.hpp"

using aura::plugin::DefaultHostServices;
using aura::plugin::ValueSource;
using nlohmann::json;

namespace {

const json kSchema = json::parse(R"({"type": "object", "properties": {
    "csv": {"type": "string"}, "threshold": {"type": "number", "default": 100},
    "limits": {"type": "object", "properties": {"strict": {"type": "boolean", "default": true}}}}})");

}  // namespace

TEST_CASE("host values: the config's own values, else its schema's defaults, else not found") {
  DefaultHostServices services;
  const json config = {{"csv", "hr.csv"}, {"limits", {{"strict", false}}}};
  const ValueSource source{config, kSchema, services};
  char buffer[16];
  std::size_t length = 0;
  CHECK(get_string(source, AURA_DOCUMENT_CONFIG, "/csv", buffer, sizeof buffer, &length) == AURA_OK);
  CHECK(std::string(buffer) == "hr.csv");
  CHECK(length == 6);
  double number = 0;
  CHECK(get_number(source, AURA_DOCUMENT_CONFIG, "/threshold", &number) == AURA_OK);  // the schema's default
  CHECK(number == 100);
  std::int32_t flag = 1;
  CHECK(get_bool(source, AURA_DOCUMENT_CONFIG, "/limits/strict", &flag) == AURA_OK);  // the config's, not the default
  CHECK(flag == 0);
  CHECK(get_number(source, AURA_DOCUMENT_CONFIG, "/missing", &number) == AURA_NOT_FOUND);
}

TEST_CASE("host values: a wrong type, a malformed pointer, a small buffer or an unknown document is a status") {
  DefaultHostServices services;
  const json config = {{"csv", "a_long_file_name.csv"}};
  const ValueSource source{config, kSchema, services};
  double number = 0;
  CHECK(get_number(source, AURA_DOCUMENT_CONFIG, "/csv", &number) == AURA_INVALID_ARGUMENT);
  CHECK(get_number(source, AURA_DOCUMENT_CONFIG, "csv", &number) == AURA_INVALID_ARGUMENT);  // no leading '/'
  CHECK(get_number(source, AURA_DOCUMENT_CONFIG, nullptr, &number) == AURA_INVALID_ARGUMENT);
  char small[8] = "xxxxxxx";
  std::size_t length = 0;
  CHECK(get_string(source, AURA_DOCUMENT_CONFIG, "/csv", small, sizeof small, &length) == AURA_INVALID_ARGUMENT);
  CHECK(length == 20);  // what it needs, without the NUL
  CHECK(small[0] == '\0');
  CHECK(get_number(source, 99, "/csv", &number) == AURA_NOT_SUPPORTED);
}

TEST_CASE("host values: the task and run documents are what read_task and read_run serve") {
  DefaultHostServices services("{}", R"({"task_dir": "/tasks/hand_layup"})");
  services.set_run(R"({"task_dir": "/tasks/hand_layup", "output_dir": null, "source": {"fps": 10.0}})");
  const json config = json::object();
  const ValueSource source{config, kSchema, services};
  char buffer[64];
  CHECK(get_string(source, AURA_DOCUMENT_TASK, "/task_dir", buffer, sizeof buffer, nullptr) == AURA_OK);
  CHECK(std::string(buffer) == "/tasks/hand_layup");
  double fps = 0;
  CHECK(get_number(source, AURA_DOCUMENT_RUN, "/source/fps", &fps) == AURA_OK);
  CHECK(fps == 10.0);
  CHECK(get_string(source, AURA_DOCUMENT_RUN, "/output_dir", buffer, sizeof buffer, nullptr) == AURA_INVALID_ARGUMENT);
}
