#include "aura/twin/episode.hpp"

#include <fstream>
#include <stdexcept>

#include <opencv2/videoio.hpp>

#include "aura/task/loader.hpp"
#include "aura/twin/person_view.hpp"
#include "aura/twin/renderer.hpp"
#include "aura/twin/source.hpp"

namespace aura::twin {

namespace fs = std::filesystem;

namespace {

std::ofstream open_out(const fs::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  return out;
}

}  // namespace

EpisodeSummary generate_episode(const task::Task& task, const fs::path& out, TwinOptions options,
                                const std::optional<fs::path>& script_file) {
  options.robot = RobotMode::expert;
  Twin twin(task, load_script(task, script_file), options);
  Renderer renderer(twin.script(), twin.render_config());
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out.string() + ": cannot create the episode folder: " + ec.message());
  const fs::path video_file = out / "workspace.mp4";
  const auto& rc = twin.render_config();
  cv::VideoWriter video(video_file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), rc.fps,
                        cv::Size(rc.width, rc.height), true);
  if (!video.isOpened()) throw std::runtime_error(video_file.string() + ": FFmpeg cannot write an mp4v video here");
  std::ofstream events = open_out(out / "events.jsonl");
  std::ofstream joints = open_out(out / "joints.jsonl");
  EpisodeSummary summary;
  PersonView person(task, twin.script());  // the person's side only (person_view.hpp)
  cv::Mat frame;
  constexpr std::uint64_t kMaxFrames = 200'000;
  while (!twin.finished()) {
    if (summary.frames >= kMaxFrames)
      throw std::runtime_error("twin: the task did not end within " + std::to_string(kMaxFrames) +
                               " frames (a step waits for an object nobody brings? see docs/twin.md)");
    for (const auto& e : twin.advance()) {
      const auto kept = person.filter(e);
      if (!kept) continue;
      events << kept->dump() << '\n';
      ++summary.events;
    }
    renderer.render(twin.scene(), frame);
    video.write(frame);
    joints << twin.joint_sample().dump() << '\n';
    ++summary.frames;
  }
  video.release();
  const nlohmann::json annotations = person.annotations(twin.annotations());
  open_out(out / "annotations.json") << annotations.dump(2) << '\n';
  if (!events || !joints) throw std::runtime_error(out.string() + ": writing events.jsonl / joints.jsonl failed");
  summary.duration_s = annotations["duration"];
  summary.interventions = annotations["interventions"].size();
  return summary;
}

int generate_episode_command(const fs::path& task_dir, const std::vector<std::string>& overrides,
                             const std::string& profile, const fs::path& out, std::optional<std::uint64_t> seed,
                             const std::string& spec, std::ostream& out_stream, std::ostream& err) {
  task::LoadOptions load;
  load.profile = profile;
  load.overrides = overrides;
  try {
    const task::Task task = task::load_task(task_dir, load);
    TwinSpec parsed = parse_twin_spec(spec.empty() ? "twin" : spec);
    if (seed) parsed.options.seed = seed;
    const EpisodeSummary s = generate_episode(task, out, parsed.options, parsed.script);
    out_stream << "episode written to " << out.string() << ": " << s.frames << " frames, " << s.duration_s
               << " s, " << s.interventions << " expert interventions, " << s.events << " events\n";
    return 0;
  } catch (const DiagnosticError& e) {
    err << join_diagnostics(e.diagnostics(), "error: ") << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace aura::twin
