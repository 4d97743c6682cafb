// Fuzzes the sim_poses message decoder: any bytes either fold into locations that are
// configured regions or are refused with std::invalid_argument (or are not JSON).
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "auraplug/sim_poses/pose_mapper.hpp"

namespace {

aura::sim_poses::Config config() {
  const nlohmann::json task = {{"scene",
                                {{"regions", {{{"id", "table"}}, {{"id", "zone"}}}},
                                 {"objects", {{{"id", "a"}}, {{"id", "b"}}}}}}};
  const nlohmann::json c = {{"objects", {"a", "b"}},
                            {"regions", {{"table", {{"center_m", {0, 0}}, {"size_m", {1, 1}}}},
                                         {"zone", {{"center_m", {0.3, 0.3}}, {"size_m", {0.2, 0.2}}}}}},
                            {"stacking", true}};
  return aura::sim_poses::parse_config(c, task);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static aura::sim_poses::PoseMapper mapper(config());
  const nlohmann::json message =
      nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) return 0;
  try {
    (void)mapper.update(message);
  } catch (const std::invalid_argument&) {
  }
  for (const auto& [id, location] : mapper.locations())
    if (location != "table" && location != "zone") __builtin_trap();
  return 0;
}
