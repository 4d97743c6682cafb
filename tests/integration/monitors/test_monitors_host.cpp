// The monitors of issue #13 through aura-host.
//
// A stop gesture mid-motion halts the simulated robot: aura-host runs
// hand_layup offline on its shipped twin episode, whose events.jsonl the test extends with
// synthetic hand_landmarks events; the gesture monitor classifies them and the decision
// engine aborts the running skill in the same cycle. With a latched stop variable and a
// safety rule over it, nothing starts until a resume gesture.
//
// The activity gate: body_keypoints events open and close the perception monitor's gate;
// once they stop, the gate falls back to always-on and says so.
//
// The performance monitor: with perception off, no skill's effect is ever observed, so each
// completed transport is classified effect_not_observed and a reactive rule asks the human.
//
// The sound monitor (when built): a spoken command that espeak-ng synthesises at test time
// triggers its skill through the task's utterance rule; so does the same command typed on
// aura-host's standard input (--stdin, a real pipe), interpreted by the same path, and a
// typed context statement moves an object in the world model; and, with ALSA, the same
// command spoken into the "microphone": a test-local ALSA `type file` PCM whose capture
// data is espeak-ng's speech.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hand_model.hpp"
#include "temp_dir.hpp"
#ifdef AURA_SOUND_ALSA
#include "auraplug/sound/speech.hpp"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTask = fs::path(AURA_SOURCE_DIR) / "tasks" / "hand_layup";
const fs::path kEpisode = kTask / "episodes" / "twin_seed7";

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Run {
  int status = -1;
  std::string out, err;
};

// `environment` prefixes the command ("NAME=value ").
Run run(const std::string& arguments, const fs::path& dir, const std::string& environment = "") {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string command = environment + "'" + AURA_HOST_EXE + "' " + arguments + " >'" + out.string() +
                              "' 2>'" + err.string() + "'";
  const int raw = std::system(command.c_str());
  return Run{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

std::vector<json> lines(const fs::path& file) {
  std::vector<json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

json read_json(const fs::path& file) { return json::parse(slurp(file)); }
void write_json(const fs::path& file, const json& j) { std::ofstream(file) << j.dump(2); }

// One gesture held from `from` to `to` (10 landmark messages per second), then no hand.
struct Hold {
  aura::test::HandSpec hand;
  double from, to;
};

// The shipped episode's video and annotations with its events plus the held gestures.
fs::path make_episode(const fs::path& dir, const std::vector<Hold>& holds) {
  const fs::path ep = dir / "episode";
  fs::create_directories(ep);
  fs::create_symlink(kEpisode / "workspace.mp4", ep / "workspace.mp4");
  fs::copy_file(kEpisode / "annotations.json", ep / "annotations.json");
  std::ofstream events(ep / "events.jsonl");
  events << slurp(kEpisode / "events.jsonl");
  for (const Hold& h : holds) {
    for (int k = 0; h.from + k * 0.1 < h.to - 1e-9; ++k) {
      aura::test::HandSpec spec = h.hand;
      spec.jitter = 1.5;  // landmarks are never exact
      spec.x += k % 3;
      events << aura::test::hands_event(h.from + k * 0.1, {aura::test::make_hand(spec)}).dump() << "\n";
    }
    for (int k = 0; k < 10; ++k) events << aura::test::hands_event(h.to + k * 0.1, {}).dump() << "\n";
  }
  return ep;
}

// hand_layup with the gesture monitor on; `latched` adds the stop variable, its safety rule
// and a second attempt for a cancelled skill, so a resume can restart it.
fs::path make_task(const fs::path& dir, bool latched, const json& extra_monitor = nullptr) {
  const fs::path task = dir / "hand_layup";
  fs::create_directories(task);
  for (const auto& entry : fs::directory_iterator(kTask)) {
    if (entry.path().filename() == "episodes") continue;
    fs::copy(entry.path(), task / entry.path().filename(), fs::copy_options::recursive);
  }
  json profile = read_json(task / "task_profile.json");
  json gesture = {{"name", "gesture"}, {"plugin", "gesture"}, {"enabled", true}, {"priority", 70}, {"config", json::object()}};
  if (latched) {
    gesture["config"]["stop_variable"] = "safety_stop";
    json schema = read_json(task / "state_schema.json");
    schema["variables"]["safety_stop"] = {{"type", "boolean"}, {"default", false}, {"description", "stop gesture latched"}};
    write_json(task / "state_schema.json", schema);
    profile["safety_rules"].push_back({{"id", "gesture_stop"},
                                       {"condition", "safety_stop == true"},
                                       {"decision", "ABORT"},
                                       {"message", "Stop gesture: the robot holds until a resume gesture."}});
    profile["workflow_config"]["decision_engine"]["config"]["max_attempts"] = 2;
  }
  // The shipped profile lists gesture and activity disabled: replace those entries.
  json& monitors = profile["workflow_config"]["monitors"];
  const auto put = [&monitors](const json& entry) {
    for (auto& m : monitors)
      if (m["name"] == entry["name"]) {
        m = entry;
        return;
      }
    monitors.push_back(entry);
  };
  put(gesture);
  if (!extra_monitor.is_null()) put(extra_monitor);
  write_json(task / "task_profile.json", profile);
  return task;
}

// Runs stop after `cycles` (5 per second of this episode): each case needs only its start.
std::string host_args(const fs::path& task, const fs::path& ep, const fs::path& out, int cycles) {
  return "--task '" + task.string() + "' --source '" + ep.string() + "' --offline blocking --mode bt-only --out '" +
         out.string() + "' --max-cycles " + std::to_string(cycles) +
         " --set workflow_config.monitors.replay.enabled=true"
         " --set 'workflow_config.monitors.replay.config={\"from\":\"events\"}'"
         " --set workflow_config.monitors.perception.enabled=false";
}

std::vector<json> decisions_of(const std::vector<json>& all, const std::string& type) {
  std::vector<json> out;
  for (const auto& d : all)
    if (d["decision"] == type) out.push_back(d);
  return out;
}

}  // namespace

TEST_CASE("an open palm mid-motion aborts the running skill through the task's reactive rule") {
  aura::test::TempDir dir;
  // In the shipped episode the robot brings the resin from 6.6 s to 23.6 s.
  const fs::path ep = make_episode(dir.path(), {{aura::test::open_palm(), 10.0, 11.0}});
  const fs::path out = dir.path() / "run";
  const Run host = run(host_args(make_task(dir.path(), false), ep, out, 150), dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  const auto decisions = lines(out / "decisions.jsonl");
  const auto aborts = decisions_of(decisions, "ABORT");
  REQUIRE(!aborts.empty());
  const json& first = aborts.front();
  // Stable after 3 messages (10.0, 10.1, 10.2): the abort comes at the first cycle after.
  CHECK(first["t"].get<double>() >= 10.2);
  CHECK(first["t"].get<double>() <= 10.4 + 1e-9);
  const std::string trace = first["trace"].dump();
  CHECK(trace.find("reactive:stop_gesture") != std::string::npos);

  const json track = read_json(out / "predicted_track.json");
  REQUIRE(!track["events"].empty());
  CHECK(track["events"][0]["skill"] == "move_resin_to_workplace");
  CHECK(track["events"][0]["end"].get<double>() == Approx(first["t"].get<double>()));
  // The run of the cancelled skill is not repeated (max_attempts 1).
  for (const auto& e : track["events"]) CHECK((e["skill"] != "move_resin_to_workplace" || e["start"] < 10.0));

  // The gesture reached the world model as an event from the gesture monitor.
  bool seen = false;
  for (const auto& e : lines(out / "evidence.jsonl"))
    if (e["source"] == "gesture" && e["patch"].contains("events") && e["patch"]["events"][0]["gesture"] == "Open_Palm")
      seen = true;
  CHECK(seen);
}

TEST_CASE("Pointing_Up latches a safety stop that holds the robot until Thumb_Up resumes it") {
  aura::test::TempDir dir;
  const fs::path ep =
      make_episode(dir.path(), {{aura::test::pointing_up(), 10.0, 10.6}, {aura::test::thumb_up(), 16.0, 16.5}});
  const fs::path out = dir.path() / "run";
  const Run host = run(host_args(make_task(dir.path(), true), ep, out, 150), dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  const auto decisions = lines(out / "decisions.jsonl");
  const auto aborts = decisions_of(decisions, "ABORT");
  REQUIRE(!aborts.empty());
  CHECK(aborts.front()["t"].get<double>() <= 10.4 + 1e-9);
  CHECK(aborts.front()["trace"].dump().find("safety:gesture_stop") != std::string::npos);
  // Held: every decision between the stop and the resume is the safety ABORT.
  for (const auto& d : decisions) {
    const double t = d["t"].get<double>();
    if (t > aborts.front()["t"].get<double>() && t < 16.2) {
      INFO(d.dump());
      CHECK(d["decision"] == "ABORT");
    }
  }
  const json track = read_json(out / "predicted_track.json");
  REQUIRE(track["events"].size() >= 2);
  CHECK(track["events"][0]["skill"] == "move_resin_to_workplace");
  CHECK(track["events"][0]["end"].get<double>() <= 10.4 + 1e-9);
  // Resumed after Thumb_Up (stable at 16.2): the skill gets its second attempt.
  CHECK(track["events"][1]["skill"] == "move_resin_to_workplace");
  CHECK(track["events"][1]["start"].get<double>() >= 16.2);
  CHECK(track["events"][1]["start"].get<double>() <= 16.6);
}

TEST_CASE("body keypoints gate the perception monitor; without them the gate is always on") {
  aura::test::TempDir dir;
  const fs::path ep = dir.path() / "episode";
  make_episode(dir.path(), {});
  {
    std::ofstream events(ep / "events.jsonl", std::ios::app);
    const auto body = [](double t, double dx) {
      json keypoints = json::array();
      for (int k = 0; k < 12; ++k) keypoints.push_back({300 + dx + 5 * k, 200 + 20 * k, 0.9});
      return json{{"t", t}, {"type", "body_keypoints"}, {"bodies", {{{"keypoints", keypoints}}}}};
    };
    for (int k = 0; k < 400; ++k) {
      const double t = k * 0.1;  // moving (15 px per message) until 20 s, then still until 40 s
      events << body(t, t < 20.0 ? 15.0 * (k % 2) : 0.0).dump() << "\n";
    }
  }
  const json activity = {{"name", "activity"}, {"plugin", "activity"}, {"priority", 10},
                         {"config", {{"threshold_px", 5.0}, {"hold_s", 1.0}, {"stale_after_s", 2.0}}}};
  const fs::path out = dir.path() / "run";
  const Run host = run("--task '" + make_task(dir.path(), false, activity).string() + "' --source '" + ep.string() +
                           "' --offline blocking --mode bt-only --max-cycles 300 --out '" + out.string() +
                           "' --set workflow_config.monitors.perception.gate=extensions.activity.active"
                           " --set workflow_config.monitors.gesture.enabled=false",
                       dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);
  const std::string log = host.out + host.err;
  CHECK(log.find("activity: no body_keypoints received yet") == std::string::npos);  // events from t=0
  CHECK(log.find("activity: no keypoints for 2.2 s: gate always on") != std::string::npos);

  const json summary = read_json(out / "summary.json");
  const json& perception = summary["monitors"]["perception"];
  INFO(perception.dump());
  // Idle from about 21 s (20 s + hold) to 42 s (40 s + stale_after_s): while it is closed,
  // every 5 fps tick past the 1 s rate is a skipped run, ~100 of them.
  CHECK(perception["skipped_gate"].get<int>() >= 95);
  CHECK(perception["skipped_gate"].get<int>() <= 110);
  CHECK(perception["calls"].get<int>() >= 30);

  bool idle_seen = false, fallback_seen = false;
  for (const auto& s : lines(out / "snapshots.jsonl")) {
    const double t = s["t"].get<double>();
    if (!s["extensions"].contains("activity")) continue;
    const json& a = s["extensions"]["activity"];
    if (t > 25 && t < 38) idle_seen = idle_seen || (a["active"] == false && a["fallback"] == false);
    if (t > 45) fallback_seen = fallback_seen || (a["active"] == true && a["fallback"] == true);
  }
  CHECK(idle_seen);
  CHECK(fallback_seen);
}

TEST_CASE("a skill whose effect is never observed is classified, and the engine reacts to it") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path(), {});
  const json performance = {{"name", "performance"}, {"plugin", "performance"}, {"enabled", true},
                            {"config", {{"observer", "perception"}, {"effect_timeout_s", 3.0}}}};
  const fs::path task = make_task(dir.path(), false, performance);
  json profile = read_json(task / "task_profile.json");
  profile["reactive_rules"].push_back({{"id", "effect_missing"}, {"on", "event"}, {"match", "skill_failure"},
                                       {"decision", "ASK_HUMAN"}, {"message", "Did the robot put it down?"}});
  write_json(task / "task_profile.json", profile);
  const fs::path out = dir.path() / "run";
  const Run host = run(host_args(task, ep, out, 250) + " --set workflow_config.monitors.gesture.enabled=false", dir.path());
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  std::vector<json> failures;
  for (const auto& e : lines(out / "evidence.jsonl"))
    if (e["source"] == "performance" && e["patch"].contains("events"))
      for (const auto& ev : e["patch"]["events"]) failures.push_back(ev);
  REQUIRE(!failures.empty());
  // move_resin_to_workplace ends at 23.6 s in this episode; 3 s later it is classified.
  CHECK(failures[0]["skill"] == "move_resin_to_workplace");
  CHECK(failures[0]["class"] == "effect_not_observed");
  for (const auto& f : failures) CHECK(f["class"] == "effect_not_observed");

  bool asked = false;
  for (const auto& d : lines(out / "decisions.jsonl")) {
    if (d["decision"] != "ASK_HUMAN" || d["trace"].dump().find("reactive:effect_missing") == std::string::npos) continue;
    const double t = d["t"].get<double>();
    if (t > 26.6 && t < 27.2) asked = true;
  }
  CHECK(asked);
}

#ifdef AURA_ESPEAK_NG
TEST_CASE("a spoken command triggers its skill") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path(), {});
  const std::string speak = std::string("'") + AURA_ESPEAK_NG + "' -w '" + (ep / "speech_1.wav").string() + "' 'bring the roller'";
  REQUIRE(std::system(speak.c_str()) == 0);
  // Between 41 s and 112 s the robot is idle in this episode; the roller is in storage.
  std::ofstream(ep / "events.jsonl", std::ios::app) << json{{"t", 50.0}, {"type", "speech"}, {"wav", "speech_1.wav"}}.dump() << "\n";
  const json sound = {{"name", "sound"}, {"plugin", "sound"}, {"enabled", true}, {"config", json::object()}};
  const fs::path out = dir.path() / "run";
  // PocketSphinx's grammar parser leaks (tests/support/lsan.supp names libsphinxbase), but
  // the host unloads the plugin before exit, so LeakSanitizer sees the leak in an unknown
  // module and no suppression can match it: leak checking is off for this one run only.
  const Run host = run(host_args(make_task(dir.path(), false, sound), ep, out, 300) +
                           " --set workflow_config.monitors.gesture.enabled=false",
                       dir.path(), "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ");
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);
  bool started = false;
  for (const auto& d : lines(out / "decisions.jsonl"))
    if (d["decision"] == "EXECUTE_ACTION" && d["action"] == "move_roller_to_workplace") {
      CHECK(d["t"].get<double>() == Approx(50.0).margin(0.21));
      CHECK(d["trace"].dump().find("reactive:ask_for_roller") != std::string::npos);
      started = true;
    }
  CHECK(started);
  const json track = read_json(out / "predicted_track.json");
  bool ran = false;
  for (const auto& e : track["events"]) ran = ran || e["skill"] == "move_roller_to_workplace";
  CHECK(ran);
}
#endif

#ifdef AURA_ESPEAK_NG
TEST_CASE("a command typed on stdin takes the path of speech and triggers its skill") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path(), {});
  const json sound = {{"name", "sound"}, {"plugin", "sound"}, {"enabled", true}, {"config", json::object()}};
  const fs::path out = dir.path() / "run";
  const fs::path err = dir.path() / "stderr.txt", log_file = dir.path() / "stdout.txt";
  // Paced at 20x real time: the lines (read at once) land in the first cycles, while the
  // robot is idle (the episode's first skill starts at 6.6 s). After them, stdin closes;
  // the run goes on to --max-cycles.
  const std::string command = "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 '" + std::string(AURA_HOST_EXE) + "' " +
                              host_args(make_task(dir.path(), false, sound), ep, out, 100) +
                              " --set workflow_config.monitors.gesture.enabled=false --speed 20 --stdin >'" +
                              log_file.string() + "' 2>'" + err.string() + "'";
  FILE* host = ::popen(command.c_str(), "w");
  REQUIRE(host != nullptr);
  std::fputs("Bring the roller, please!\nthe hardener bottle is already on the workplace\n\n", host);
  const int raw = ::pclose(host);
  const std::string log = slurp(log_file) + slurp(err);
  INFO(log);
  REQUIRE(WIFEXITED(raw));
  REQUIRE(WEXITSTATUS(raw) == 0);
  CHECK(log.find("stdin: end of input; the run goes on") != std::string::npos);
  CHECK(read_json(out / "summary.json")["stopped_by"] == "max_cycles");

  // One interpreted utterance from the sound monitor, no raw copy from the runtime.
  std::vector<json> from_sound;
  for (const auto& e : lines(out / "evidence.jsonl")) {
    if (!e["patch"].contains("events")) continue;
    for (const auto& ev : e["patch"]["events"]) {
      if (e["source"] == "sound") from_sound.push_back(ev);
      else CHECK(ev.value("type", "") != "utterance");
    }
  }
  REQUIRE(from_sound.size() == 2);
  CHECK(from_sound[0] == json{{"type", "utterance"}, {"text", "Bring the roller, please!"}, {"confidence", 1.0},
                              {"channel", "stdin"}, {"skill", "move_roller_to_workplace"}, {"item", "roller"}});
  CHECK(from_sound[1] == json{{"type", "context_statement"}, {"text", "the hardener bottle is already on the workplace"},
                              {"confidence", 1.0}, {"channel", "stdin"}, {"object", "hardener_bottle"}, {"location", "workplace"}});

  bool started = false;
  for (const auto& d : lines(out / "decisions.jsonl"))
    if (d["decision"] == "EXECUTE_ACTION" && d["action"] == "move_roller_to_workplace") {
      CHECK(d["trace"].dump().find("reactive:ask_for_roller") != std::string::npos);
      started = true;
    }
  CHECK(started);
  // The context statement is in the world model, with the sound monitor as its source.
  bool moved = false;
  for (const auto& s : lines(out / "snapshots.jsonl"))
    if (s["objects"]["hardener_bottle"]["location"] == "workplace") {
      CHECK(s["monitors"]["sound"]["result"]["objects"]["hardener_bottle"]["location"] == "workplace");
      moved = true;
      break;
    }
  CHECK(moved);
}
#endif

#if defined(AURA_ESPEAK_NG) && defined(AURA_SOUND_ALSA)
TEST_CASE("a command spoken into the microphone (ALSA) triggers its skill in a live run") {
  aura::test::TempDir dir;
  const fs::path wav = dir.path() / "speech.wav", raw = dir.path() / "speech.raw", conf = dir.path() / "asound.conf";
  const std::string speak = std::string("'") + AURA_ESPEAK_NG + "' -w '" + wav.string() + "' 'bring the roller'";
  REQUIRE(std::system(speak.c_str()) == 0);
  std::vector<std::int16_t> pcm(8000, 0);  // half a second of silence first
  const auto speech = aura::sound::read_wav_16k(wav);
  pcm.insert(pcm.end(), speech.begin(), speech.end());
  std::ofstream(raw, std::ios::binary).write(reinterpret_cast<const char*>(pcm.data()), static_cast<std::streamsize>(pcm.size() * 2));
  // After the file, the null slave gives silence, which ends the utterance.
  std::ofstream(conf) << "pcm.mic {\n  type file\n  slave.pcm { type null }\n  file \"/dev/null\"\n  infile \"" << raw.string()
                      << "\"\n  format raw\n}\n";
  const json sound = {{"name", "sound"}, {"plugin", "sound"}, {"enabled", true},
                      {"config", {{"input", {{"alsa", {{"device", "mic"}, {"config_file", conf.string()}}}}}}}};
  const fs::path out = dir.path() / "run";
  const Run host = run("--task '" + make_task(dir.path(), false, sound).string() +
                           "' --source pattern:64x48@10:6 --live --mode bt-only --out '" + out.string() +
                           "' --set workflow_config.monitors.perception.enabled=false"
                           " --set workflow_config.monitors.gesture.enabled=false",
                       dir.path(), "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ");
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);
  std::vector<json> heard;
  for (const auto& e : lines(out / "evidence.jsonl"))
    if (e["source"] == "sound")
      for (const auto& ev : e["patch"]["events"]) heard.push_back(ev);
  REQUIRE(heard.size() == 1);
  CHECK(heard[0]["channel"] == "microphone");
  CHECK(heard[0]["text"] == "bring the roller");
  CHECK(heard[0]["skill"] == "move_roller_to_workplace");
  bool started = false;
  for (const auto& d : lines(out / "decisions.jsonl"))
    if (d["decision"] == "EXECUTE_ACTION" && d["action"] == "move_roller_to_workplace")
      started = started || d["trace"].dump().find("reactive:ask_for_roller") != std::string::npos;
  CHECK(started);
}
#endif

#ifdef AURA_ESPEAK_NG
// Issue #23: the bt-only conflict question answered by voice. hand_layup's copy lets
// return_hardener_to_storage dispatch after consolidate_laminate too, so at 173.8 s (the
// step completes) it and return_resin_to_storage are both eligible: the engine asks, the
// runtime opens the question's context and speaks it (the voice writes WAVs under
// --out/speech and, with --record, into the episode); at 176 s the person says "the
// hardener" (an espeak-ng WAV, recognised by PocketSphinx) and the hardener skill runs.
// The earlier timer question (120 s) gets no answer: a logged timeout with the default.
TEST_CASE("a spoken answer to the conflict question runs the hardener skill") {
  aura::test::TempDir dir;
  const fs::path ep = make_episode(dir.path(), {});
  const std::string speak = std::string("'") + AURA_ESPEAK_NG + "' -w '" + (ep / "answer.wav").string() + "' 'the hardener'";
  REQUIRE(std::system(speak.c_str()) == 0);
  std::ofstream(ep / "events.jsonl", std::ios::app) << json{{"t", 176.0}, {"type", "speech"}, {"wav", "answer.wav"}}.dump() << "\n";
  const json sound = {{"name", "sound"}, {"plugin", "sound"}, {"enabled", true}, {"config", json::object()}};
  const fs::path task = make_task(dir.path(), false, sound);
  json skills = read_json(task / "robot_skills.json");
  for (auto& s : skills["skills"])
    if (s["id"] == "return_hardener_to_storage") {
      s["trigger_after_steps"] = {"consolidate_laminate"};
      s["preconditions"] = "hardener_bottle.location == workplace and consolidated == true";
    }
  write_json(task / "robot_skills.json", skills);
  json profile = read_json(task / "task_profile.json");
  profile["workflow_config"]["voice"] = {{"voice", "en-us"}, {"rate_wpm", 170}, {"output", "wav"}};
  profile["workflow_config"]["dialogue"] = {{"timeout_s", 15}, {"on_timeout", "wait"}};
  write_json(task / "task_profile.json", profile);
  const fs::path out = dir.path() / "run", rec = dir.path() / "rec";
  const Run host = run(host_args(task, ep, out, 900) + " --set workflow_config.monitors.gesture.enabled=false --record '" +
                           rec.string() + "'",
                       dir.path(), "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ");
  INFO(host.out << host.err);
  REQUIRE(host.status == 0);

  const auto decisions = lines(out / "decisions.jsonl");
  double asked_t = -1, answered_t = -1;
  for (const auto& d : decisions) {
    if (d["decision"] == "ASK_HUMAN" && asked_t < 0 && d["message"].get<std::string>().find("return_hardener_to_storage") != std::string::npos)
      asked_t = d["t"].get<double>();
    if (d["decision"] == "EXECUTE_ACTION" && d["action"] == "return_hardener_to_storage") {
      answered_t = d["t"].get<double>();
      CHECK(d["trace"].dump().find("dialogue:answer") != std::string::npos);
      CHECK(d["trace"].dump().find("the hardener") != std::string::npos);
    }
  }
  CHECK(asked_t == Approx(173.8).margin(0.5));
  CHECK(answered_t == Approx(176.0).margin(0.5));
  const json summary = read_json(out / "summary.json");
  INFO(summary["skills"].dump());
  bool ran = false;  // the robot ran it (until --max-cycles ended the run)
  for (const auto& r : summary["skills"])
    if (r["skill"] == "return_hardener_to_storage") ran = r["start"].get<double>() == Approx(176.0).margin(0.5);
  CHECK(ran);

  // The world events: the questions spoken (WAVs), the first timed out, the second answered.
  std::vector<json> spoken, closed;
  for (const auto& row : lines(out / "evidence.jsonl")) {
    if (row["source"] != "runtime" || !row["patch"].contains("events")) continue;
    for (const auto& e : row["patch"]["events"]) {
      if (e["type"] == "robot_spoken") spoken.push_back(e);
      if (e["type"] == "dialogue_timeout" || e["type"] == "dialogue_answered") closed.push_back(e);
    }
  }
  REQUIRE(spoken.size() >= 2);
  for (const auto& s : spoken) {
    CHECK(s.value("error", "") == "");
    REQUIRE(s.contains("wav"));
    CHECK(fs::file_size(s["wav"].get<std::string>()) > 44 + 22050);  // over half a second of audio
  }
  CHECK(spoken[0]["text"] == "Do you need anything for the next step?");
  REQUIRE(closed.size() == 2);
  CHECK(closed[0]["type"] == "dialogue_timeout");
  CHECK(closed[0]["question"] == "Do you need anything for the next step?");
  CHECK(closed[0]["default"] == "wait");
  CHECK(closed[1]["type"] == "dialogue_answered");
  CHECK(closed[1]["answer"] == "the hardener");
  CHECK(closed[1]["skill"] == "return_hardener_to_storage");
  const std::string log = host.out + host.err;
  CHECK(log.find("dialogue: no answer to \"Do you need anything for the next step?\" within 15.0 s") != std::string::npos);

  // The recorded episode holds the robot's speech, listed in its session events.
  int audio = 0;
  for (const auto& e : lines(rec / "session.jsonl")) {
    if (e["type"] != "robot_speech_audio") continue;
    ++audio;
    CHECK(fs::file_size(rec / e["wav"].get<std::string>()) > 44 + 22050);
  }
  CHECK(audio == static_cast<int>(spoken.size()));
}
#endif
