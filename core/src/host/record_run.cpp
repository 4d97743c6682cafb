#include "record_run.hpp"

#include <system_error>

#include "aura/source/frame_source.hpp"

namespace aura::host {

namespace fs = std::filesystem;

namespace {

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

std::shared_ptr<record::RecorderTap> start_recording(const HostRunOptions& options, std::ostream& err) {
  if (!options.record_dir) return nullptr;
  const fs::path& dir = *options.record_dir;
  if (options.run.out_dir && same_folder(*options.run.out_dir, dir)) {
    err << "error: --record " << dir.string() << ": the same folder as --out (both write summary.json); the run goes "
        << "on without recording\n";
    return nullptr;
  }
  record::RecorderOptions recorder;
  recorder.dir = dir;
  recorder.block_when_full = options.run.clock != runtime::ClockMode::live;
  recorder.source = options.run.source;
  std::shared_ptr<record::RecorderTap> tap;
  try {
    tap = std::make_shared<record::RecorderTap>(std::move(recorder));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "; the run goes on without recording\n";
    return nullptr;
  }
  if (!options.record_wrist.empty()) {
    try {
      tap->add_wrist_source(source::open_source(options.record_wrist));
    } catch (const std::exception& e) {
      err << "error: --record-wrist " << options.record_wrist << ": " << e.what()
          << "; the recording goes on without a wrist camera\n";
    }
  }
  return tap;
}

void report_recording(const record::RecorderTap& recorder, std::ostream& out, std::ostream& err) {
  auto& r = const_cast<record::RecorderTap&>(recorder).recorder();
  const nlohmann::json s = r.summary();
  out << "recording: " << r.dir().string() << ":";
  for (const auto& [name, stream] : s["streams"].items())
    out << " " << name << ".mp4 " << stream["frames_written"].get<std::uint64_t>() << " frames ("
        << stream["frames_dropped"].get<std::uint64_t>() << " dropped),";
  out << " " << s["robot_samples"].get<std::uint64_t>() << " robot samples, " << s["interventions"].get<std::size_t>()
      << " interventions\n";
  if (auto e = r.error()) err << "error: the recording stopped early: " << *e << "\n";
}

}  // namespace aura::host
