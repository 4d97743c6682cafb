#include "aura/action/named_positions.hpp"
#include "aura/json/parse.hpp"
#include "aura/json/text_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

namespace aura::action {

namespace {

constexpr double kUnitTolerance = 1e-3;

class Collector {
 public:
  explicit Collector(std::string file) : file_(std::move(file)) {}
  void add(std::string pointer, std::string message) {
    diagnostics_.push_back(Diagnostic{file_, std::move(pointer), 0, 0, std::move(message)});
  }
  bool empty() const { return diagnostics_.empty(); }
  [[noreturn]] void raise() { throw DiagnosticError(std::move(diagnostics_)); }

 private:
  std::string file_;
  std::vector<Diagnostic> diagnostics_;
};

// Reads an array of exactly n finite numbers; reports and returns nullopt otherwise.
template <int N>
std::optional<Eigen::Matrix<double, N, 1>> numbers(const nlohmann::json& v, const std::string& ptr,
                                                   Collector& out) {
  if (!v.is_array() || v.size() != static_cast<std::size_t>(N)) {
    out.add(ptr, "found " + (v.is_array() ? "an array of " + std::to_string(v.size()) : describe_json(v)) +
                     ", expected an array of " + std::to_string(N) + " numbers");
    return std::nullopt;
  }
  Eigen::Matrix<double, N, 1> r;
  bool ok = true;
  for (int i = 0; i < N; ++i) {
    const auto& e = v[static_cast<std::size_t>(i)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      out.add(ptr + "/" + std::to_string(i), "found " + describe_json(e) + ", expected a finite number");
      ok = false;
    } else {
      r[i] = e.get<double>();
    }
  }
  if (!ok) return std::nullopt;
  return r;
}

bool is_extension(const std::string& key) { return key.rfind("x-", 0) == 0; }

void check_description(const nlohmann::json& v, const std::string& ptr, Collector& out) {
  if (!v.is_string()) out.add(ptr, "found " + describe_json(v) + ", expected a string");
}

std::optional<Pose> read_pose(const nlohmann::json& v, const std::string& ptr, Collector& out) {
  if (!v.is_object()) {
    out.add(ptr, "found " + describe_json(v) + ", expected an object with position and orientation");
    return std::nullopt;
  }
  for (const auto& [key, _] : v.items())
    if (key != "position" && key != "orientation" && !is_extension(key))
      out.add(ptr + "/" + key, "unknown field \"" + key + "\", expected position or orientation");
  std::optional<Eigen::Vector3d> position;
  std::optional<Eigen::Vector4d> orientation;
  if (!v.contains("position"))
    out.add(ptr, "missing field \"position\" ([x, y, z] in metres)");
  else
    position = numbers<3>(v["position"], ptr + "/position", out);
  if (!v.contains("orientation"))
    out.add(ptr, "missing field \"orientation\" ([qw, qx, qy, qz])");
  else
    orientation = numbers<4>(v["orientation"], ptr + "/orientation", out);
  if (!position || !orientation) return std::nullopt;
  const double norm = orientation->norm();
  if (std::abs(norm - 1.0) > kUnitTolerance) {
    std::ostringstream m;
    m << "found a quaternion of norm " << norm << ", expected a unit quaternion (tolerance 1e-3)";
    out.add(ptr + "/orientation", m.str());
    return std::nullopt;
  }
  Pose p;
  p.position = *position;
  p.orientation = Eigen::Quaterniond((*orientation)[0], (*orientation)[1], (*orientation)[2],
                                     (*orientation)[3])
                      .normalized();
  return p;
}

std::string escape_pointer(const std::string& key) {
  std::string r;
  for (char c : key) {
    if (c == '~')
      r += "~0";
    else if (c == '/')
      r += "~1";
    else
      r += c;
  }
  return r;
}

std::string read_file(const std::filesystem::path& file) { return aura::json::read_text_file_or_throw(file); }

nlohmann::ordered_json parse_json_text(const std::string& text, const std::string& file) {
  return aura::json::parse_text_or_throw<nlohmann::ordered_json>(text, file);
}

void write_all(int fd, const std::string& data, const std::filesystem::path& path) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("writing " + path.string() + ": " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

void fsync_path(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw std::runtime_error("opening " + path.string() + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error("fsync " + path.string() + ": " + std::strerror(errno));
}

}  // namespace

NamedPositions NamedPositions::from_json(const nlohmann::json& document, const std::string& file) {
  Collector out(file);
  NamedPositions result;
  if (!document.is_object()) {
    out.add("", "found " + describe_json(document) + ", expected an object with \"positions\"");
    out.raise();
  }
  for (const auto& [key, value] : document.items()) {
    if (key == "description") check_description(value, "/description", out);
    else if (key != "positions" && !is_extension(key))
      out.add("/" + escape_pointer(key), "unknown field \"" + key + "\", expected positions or description");
  }
  if (!document.contains("positions")) {
    out.add("", "missing field \"positions\"");
    out.raise();
  }
  const auto& positions = document["positions"];
  if (!positions.is_object()) {
    out.add("/positions", "found " + describe_json(positions) + ", expected an object of named positions");
    out.raise();
  }
  for (const auto& [name, entry] : positions.items()) {
    const std::string ptr = "/positions/" + escape_pointer(name);
    if (name.empty()) out.add(ptr, "found an empty name, expected a position name");
    if (!entry.is_object()) {
      out.add(ptr, "found " + describe_json(entry) + ", expected an object with joints and/or pose");
      continue;
    }
    NamedPosition p;
    for (const auto& [key, value] : entry.items()) {
      if (key == "description") check_description(value, ptr + "/description", out);
      else if (key != "joints" && key != "pose" && !is_extension(key))
        out.add(ptr + "/" + escape_pointer(key), "unknown field \"" + key + "\", expected joints, pose or description");
    }
    if (entry.contains("joints")) p.joints = numbers<6>(entry["joints"], ptr + "/joints", out);
    if (entry.contains("pose")) p.pose = read_pose(entry["pose"], ptr + "/pose", out);
    if (!entry.contains("joints") && !entry.contains("pose"))
      out.add(ptr, "an entry needs \"joints\" or \"pose\" (or both)");
    if (p.joints && !JointLimits::ur5().contains(*p.joints))
      out.add(ptr + "/joints", "joint value outside the UR5 limits [-2*pi, 2*pi]");
    result.entries_[name] = std::move(p);
  }
  if (!out.empty()) out.raise();
  return result;
}

NamedPositions NamedPositions::load(const std::filesystem::path& file) {
  return from_json(aura::json::parse_text_or_throw(read_file(file), file.string()), file.string());
}

const NamedPosition* NamedPositions::find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

void NamedPositions::set(const std::string& name, NamedPosition position) {
  entries_[name] = std::move(position);
}

Pose NamedPositions::pose_of(const NamedPosition& position) const {
  if (position.pose) return *position.pose;
  return to_pose(ur5::forward(*position.joints));
}

nlohmann::json to_json(const NamedPosition& position) {
  nlohmann::json j = nlohmann::json::object();
  if (position.joints) {
    j["joints"] = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) j["joints"].push_back((*position.joints)[i]);
  }
  if (position.pose) {
    const auto& p = *position.pose;
    j["pose"] = {{"position", {p.position.x(), p.position.y(), p.position.z()}},
                 {"orientation",
                  {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()}}};
  }
  return j;
}

void append_named_position(const std::filesystem::path& file, const std::string& name,
                           const NamedPosition& position) {
  if (name.empty()) throw std::invalid_argument("teach-in: a position needs a name");
  if (!position.joints && !position.pose)
    throw std::invalid_argument("teach-in: position \"" + name + "\" has neither joints nor pose");
  nlohmann::ordered_json document = {{"positions", nlohmann::ordered_json::object()}};
  if (std::filesystem::exists(file)) {
    document = parse_json_text(read_file(file), file.string());
    (void)NamedPositions::from_json(nlohmann::json::parse(document.dump()), file.string());
  }
  document["positions"][name] = nlohmann::ordered_json::parse(to_json(position).dump());
  // Validate what we are about to write, so a bad entry never reaches the disk.
  (void)NamedPositions::from_json(nlohmann::json::parse(document.dump()), file.string());
  const std::string text = document.dump(2) + "\n";

  const std::filesystem::path temp = file.string() + ".tmp";
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("creating " + temp.string() + ": " + std::strerror(errno));
  try {
    write_all(fd, text, temp);
    if (::fsync(fd) != 0)
      throw std::runtime_error("fsync " + temp.string() + ": " + std::strerror(errno));
  } catch (...) {
    ::close(fd);
    std::filesystem::remove(temp);
    throw;
  }
  ::close(fd);
  std::error_code ec;
  std::filesystem::rename(temp, file, ec);
  if (ec) {
    std::filesystem::remove(temp);
    throw std::runtime_error("renaming " + temp.string() + " over " + file.string() + ": " + ec.message());
  }
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  fsync_path(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
}

}  // namespace aura::action
