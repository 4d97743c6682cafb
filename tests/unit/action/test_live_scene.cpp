// The live scene's pieces (live_scene.hpp): geometry and places from collision_scene.json
// and twin.json, the world snapshot's objects placed as volumes (or left out, and why), the
// objects a skill acts on, and bad entries named by file and pointer.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "aura/action/live_scene.hpp"
#include "aura/json/diagnostic.hpp"
#include "temp_dir.hpp"

using namespace aura::action;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path kFixture = fs::path(AURA_SOURCE_DIR) / "tests/fixtures/live_scene";

json world_with(const json& objects) {
  return {{"objects", objects}, {"agents", {{"robot", {{"kind", "robot"}}}, {"human", {{"kind", "human"}}}}}};
}

void write(const fs::path& file, const json& doc) { std::ofstream(file) << doc.dump(2); }

}  // namespace

TEST_CASE("live scene: a declared object at a declared place becomes a box there; held, unknown or unsized ones do not") {
  const CollisionScene none;
  const LiveSceneSpec spec = load_live_scene_spec(kFixture, none);
  REQUIRE(spec.objects.count("panel"));
  CHECK(spec.objects.at("panel").size.isApprox(Eigen::Vector3d(0.1, 0.03, 0.6)));

  const LiveObjects on_path = place_world_objects(spec, world_with({{"panel", {{"location", "path"}}}}), {}, none);
  REQUIRE(on_path.boxes.size() == 1);
  CHECK(on_path.boxes[0].name == "panel");
  CHECK(on_path.boxes[0].pose.translation().isApprox(Eigen::Vector3d(-0.61, -0.11, 0.3)));  // base at z = 0
  CHECK_THAT(on_path.describe(), Catch::Contains("panel (box 0.100 x 0.030 x 0.600 m at [-0.610, -0.110, 0.000])"));

  for (const std::string where : {"human", "robot", "unknown"})
    CHECK(place_world_objects(spec, world_with({{"panel", {{"location", where}}}}), {}, none).empty());
  CHECK(place_world_objects(spec, world_with({{"panel", {{"location", "path"}}}}), {"panel"}, none).empty());

  const LiveObjects odd = place_world_objects(
      spec, world_with({{"panel", {{"location", "shelf_3"}}}, {"cup", {{"location", "path"}}}}), {}, none);
  CHECK(odd.empty());
  REQUIRE(odd.notes.size() == 1);
  CHECK_THAT(odd.notes[0], Catch::Contains("panel: at \"shelf_3\", which no scene box or place of the object locates"));
  CHECK(odd.unsized == std::vector<std::string>{"cup"});

  // A static object of the same name wins: it is not added twice.
  CollisionScene with_panel;
  with_panel.boxes.push_back(SceneBox{"panel", Eigen::Isometry3d::Identity(), Eigen::Vector3d::Constant(0.1)});
  CHECK(place_world_objects(spec, world_with({{"panel", {{"location", "path"}}}}), {}, with_panel).empty());
}

TEST_CASE("live scene: twin.json objects stand at their slot on the region's slab when the scene asks for them") {
  aura::test::TempDir dir;
  write(dir.path() / "twin.json",
        {{"objects",
          {{"bottle", {{"shape", "circle"}, {"size_m", {0.06, 0.06}}, {"slots", {{"bench", {-0.4, 0.2}}}}}},
           {"tray", {{"shape", "box"}, {"size_m", {0.2, 0.1}}, {"slots", {{"bench", {-0.5, -0.2}}}}}}}}});
  CollisionScene scene;  // the bench's slab, as twin.json regions derive it: top at z = 0.1
  scene.boxes.push_back(SceneBox{"bench", Eigen::Isometry3d(Eigen::Translation3d(-0.45, 0.0, 0.085)), Eigen::Vector3d(0.4, 0.6, 0.03)});
  const json world = world_with({{"bottle", {{"location", "bench"}}}, {"tray", {{"location", "bench"}}}});

  // Without "live_objects_from_twin" the twin's flat objects are not sized: not obstacles.
  LiveObjects off = place_world_objects(load_live_scene_spec(dir.path(), scene), world, {}, scene);
  CHECK(off.empty());
  CHECK(off.unsized.size() == 2);

  write(dir.path() / "collision_scene.json", {{"live_objects_from_twin", true}, {"live_objects_height_m", 0.2}});
  const LiveObjects on = place_world_objects(load_live_scene_spec(dir.path(), scene), world, {}, scene);
  REQUIRE(on.cylinders.size() == 1);
  CHECK(on.cylinders[0].radius == Approx(0.03));
  CHECK(on.cylinders[0].height == Approx(0.2));
  CHECK(on.cylinders[0].pose.translation().isApprox(Eigen::Vector3d(-0.4, 0.2, 0.2)));  // 0.1 + 0.2 / 2
  REQUIRE(on.boxes.size() == 1);
  CHECK(on.boxes[0].size.isApprox(Eigen::Vector3d(0.2, 0.1, 0.2)));

  write(dir.path() / "collision_scene.json", {{"live_objects_from_twin", true}, {"live_objects", false}});
  CHECK(place_world_objects(load_live_scene_spec(dir.path(), scene), world, {}, scene).empty());
}

TEST_CASE("live scene: the objects a skill acts on, and bad entries named by file and pointer") {
  const json world = world_with({{"cup", {{"location", "bench"}}}, {"kettle", {{"location", "bench"}}}, {"tray", {{"location", "bench"}}}});
  const json definition = {{"effects", {{"cup.location", "counter"}}}, {"preconditions", "kettle.lid == open"}};
  CHECK(objects_of_skill(definition, {{"item", "tray"}}, world) == std::set<std::string>{"cup", "kettle", "tray"});
  CHECK(objects_of_skill(json::object(), json::object(), world).empty());

  aura::test::TempDir dir;
  const auto problems = [&](const json& doc) {
    write(dir.path() / "collision_scene.json", doc);
    try {
      (void)load_live_scene_spec(dir.path(), CollisionScene{});
    } catch (const aura::DiagnosticError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(problems({{"objects", {{"x", {{"size_m", {0.1, -0.1, 0.1}}}}}}}), Catch::Contains("/objects/x/size_m: expected positive sides"));
  CHECK_THAT(problems({{"objects", {{"x", {{"size_m", {0.1, 0.1, 0.1}}, {"radius_m", 0.1}}}}}}),
             Catch::Contains("/objects/x: expected either \"size_m\""));
  CHECK_THAT(problems({{"objects", {{"x", {{"radius_m", 0.1}, {"height_m", "tall"}}}}}}),
             Catch::Contains("/objects/x/height_m: found string"));
  CHECK_THAT(problems({{"objects", {{"x", {{"size_m", {0.1, 0.1, 0.1}}, {"colour", "red"}}}}}}),
             Catch::Contains("/objects/x/colour: unknown field"));
  CHECK_THAT(problems({{"objects", {{"x", {{"size_m", {0.1, 0.1, 0.1}}, {"places", {{"bench", {1, 2}}}}}}}}}),
             Catch::Contains("/objects/x/places/bench: found an array"));
  CHECK_THAT(problems({{"live_objects", "yes"}}), Catch::Contains("collision_scene.json: /live_objects: found string"));
}
