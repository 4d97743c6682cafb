// The intent monitor plugin (paper §3.3.1): on each call it sends the last K frames (and
// an optional anchor image), the DAG, the state schema and the previous belief to the
// model through host->model_chat, checks the structured answer against the task, emits the
// accepted parts as evidence and logs the call to intent.jsonl.
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <aura/plugin.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aura/eval/intent.hpp"
#include "aura/eval/track.hpp"
#include "aura/intent/answer.hpp"
#include "aura/intent/config.hpp"
#include "aura/intent/prompt.hpp"
#include "aura/intent/run.hpp"
#include "aura/json/diagnostic.hpp"
#include "aura/model/chat_request.hpp"
#include "aura/model/chat_response.hpp"
#include "aura/model/codec.hpp"
#include "aura/model/errors.hpp"

namespace aura::intent {
namespace {

nlohmann::json parse_json(std::string_view text, const char* what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error and out_of_range alike
    throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("intent: ") + what + " is not JSON: " + e.what());
  }
}

std::string read_file(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("intent: cannot read the ") + what + " " + path.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

cv::Mat bgr_of(const sdk::Frame& f) {
  auto* data = const_cast<std::uint8_t*>(f.data);
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  cv::Mat out;
  switch (f.pixel_format) {
    case AURA_PIXEL_BGR8: return cv::Mat(h, w, CV_8UC3, data, f.stride);
    case AURA_PIXEL_RGB8: cv::cvtColor(cv::Mat(h, w, CV_8UC3, data, f.stride), out, cv::COLOR_RGB2BGR); return out;
    case AURA_PIXEL_BGRA8: return cv::Mat(h, w, CV_8UC4, data, f.stride);
    case AURA_PIXEL_GRAY8: return cv::Mat(h, w, CV_8UC1, data, f.stride);
    default:
      throw sdk::Error(AURA_INVALID_ARGUMENT, "intent: unsupported pixel format " + std::to_string(f.pixel_format));
  }
}

struct WindowFrame {
  double t = 0.0;
  std::string url;   // data:image/jpeg;base64,...
  std::string hash;  // sha256 of the data URL (as in the model cache's files)
};

std::string times(const std::deque<WindowFrame>& window) {
  std::string out;
  for (const auto& f : window) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", f.t);
    out += (out.empty() ? "" : ", ") + std::string(buf);
  }
  return out;
}

}  // namespace

class IntentMonitor final : public sdk::Monitor {
 public:
  static constexpr const char* kName = "intent";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "Tracks the SOP with a vision-language model: step statuses, current and next action, state variables";
  static constexpr const char* kConfigSchema = aura::intent::kConfigSchema;

  IntentMonitor(sdk::Host host, std::string_view config_json)
      : Monitor(host), config_(parse_config(parse_json(config_json, "config"))), task_(load_task(host)) {
    const std::optional<std::string> run_text = host.read_run();
    if (!run_text)
      throw sdk::Error(AURA_NOT_SUPPORTED,
                       "intent: this host does not describe the run (read_run needs AURA ABI 1.1); upgrade aura-host");
    const nlohmann::json run = parse_json(*run_text, "read_run's answer");
    if (!run.is_object()) throw sdk::Error(AURA_ERROR, "intent: read_run's answer is not a JSON object");
    const std::string task_dir = run.value("task_dir", nlohmann::json()).is_string() ? run["task_dir"].get<std::string>()
                                                                                        : task_.task_dir;
    if (run.value("output_dir", nlohmann::json()).is_string() && !config_.log.empty())
      log_path_ = std::filesystem::path(run["output_dir"].get<std::string>()) / config_.log;
    load_prompt(task_dir);
    if (!config_.anchor_image.empty()) load_anchor(task_dir);
    if (config_.previous_state == PreviousState::ground_truth) load_ground_truth(run, task_dir);
    belief_ = Belief::initial(task_);
    schema_ = answer_schema(task_);
  }

  void start() override {
    if (!log_path_ || log_.is_open()) return;
    std::error_code ec;
    std::filesystem::create_directories(log_path_->parent_path(), ec);
    log_.open(*log_path_, std::ios::trunc);
    if (!log_) throw sdk::Error(AURA_ERROR, "intent: cannot write " + log_path_->string());
  }

  void stop() override {
    if (log_.is_open()) log_.close();
  }

  void on_frame(const sdk::Frame& frame) override {
    const double t = static_cast<double>(frame.timestamp_ns) / 1e9;
    add_to_window(frame, t);
    const nlohmann::json previous = previous_state(t);
    const std::string prompt = render(template_, prompt_values(previous));
    const nlohmann::json request = build_request(prompt);

    nlohmann::json record = {{"t", t}, {"previous_state_mode", to_string(config_.previous_state)},
                             {"prompt", prompt}, {"images", image_hashes()}};
    const auto start = std::chrono::steady_clock::now();
    std::string response_text;
    std::string error;
    try {
      response_text = host().model_chat(request.dump());
    } catch (const sdk::Error& e) {
      error = std::string("model call failed: ") + e.what();
    }
    record["latency_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    Validation validation;
    validation.belief = belief_;
    if (error.empty()) {
      try {
        const model::ChatResponse response = model::parse_chat_response(response_text);
        record["response"] = response.content;
        const nlohmann::json answer = response.content_json();
        record["parsed"] = answer;
        validation = validate_answer(answer, task_, belief_);
      } catch (const model::ModelError& e) {
        error = std::string("unusable answer: ") + e.what();
      }
    }
    if (!error.empty()) {
      record["error"] = error;
      if (failures_++ == 0) host().warn("intent: " + error + "; the previous state is kept");
    } else {
      failures_ = 0;
    }
    if (!validation.rejected.empty()) {
      record["rejected"] = validation.rejected;
      host().warn("intent: at t=" + std::to_string(t) + " the answer was " +
                  (validation.refused ? "refused" : "partly rejected") + ": " + validation.rejected.front() +
                  (validation.rejected.size() > 1 ? " (+" + std::to_string(validation.rejected.size() - 1) + " more)" : ""));
    }
    belief_ = validation.belief;
    if (!validation.evidence.empty())
      sdk::check(host().emit_evidence(validation.evidence.dump()), "intent: emit_evidence");

    const nlohmann::json b = belief_.to_json();
    for (const char* key : {"steps", "current_action", "next_action", "state", "confidence"}) record[key] = b[key];
    record["reasoning"] = validation.reasoning;
    if (log_.is_open()) {
      log_ << record.dump() << '\n';
      log_.flush();
    }
  }

  std::string capabilities() const override {
    nlohmann::json caps = {{"slow", true}, {"streams", {"workspace"}}};
    if (config_.every_n_frames) caps["every_n_frames"] = *config_.every_n_frames;
    else caps["every_s"] = config_.every_s.value_or(2.0);
    caps["gate"] = config_.gate;
    if (config_.latency_s) caps["latency_s"] = *config_.latency_s;
    return caps.dump();
  }

 private:
  static TaskModel load_task(const sdk::Host& host) {
    try {
      return TaskModel::from_read_task(parse_json(host.read_task(), "read_task's answer"));
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, std::string("intent: ") + e.what());
    }
  }

  // config.prompt, else <task>/prompts/intent.md, else the built-in template.
  void load_prompt(const std::string& task_dir) {
    std::filesystem::path file;
    if (!config_.prompt.empty()) {
      file = std::filesystem::path(config_.prompt);
      if (file.is_relative()) file = std::filesystem::path(task_dir) / file;
    } else if (std::filesystem::exists(std::filesystem::path(task_dir) / "prompts" / "intent.md")) {
      file = std::filesystem::path(task_dir) / "prompts" / "intent.md";
    }
    template_ = file.empty() ? std::string(kDefaultPrompt) : read_file(file, "prompt template");
    try {
      (void)nlohmann::json(template_).dump();  // it goes into JSON request bodies
    } catch (const nlohmann::json::exception&) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, "intent: " + file.string() + ": the prompt template is not valid UTF-8");
    }
    const auto problems = check_template(template_);
    if (!problems.empty()) {
      std::string text;
      for (const auto& p : problems) text += "\nintent: " + (file.empty() ? std::string("built-in prompt") : file.string()) + ": " + p;
      throw sdk::Error(AURA_INVALID_ARGUMENT, text.substr(1));
    }
  }

  void load_anchor(const std::string& task_dir) {
    std::filesystem::path file(config_.anchor_image);
    if (file.is_relative()) file = std::filesystem::path(task_dir) / file;
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (image.empty())
      throw sdk::Error(AURA_INVALID_ARGUMENT,
                       "intent: config.anchor_image: cannot read an image from " + file.string());
    anchor_url_ = model::jpeg_data_url(image, image_options());
    anchor_hash_ = model::sha256_hex(anchor_url_);
  }

  void load_ground_truth(const nlohmann::json& run, const std::string& task_dir) {
    std::optional<std::filesystem::path> file;
    try {
      file = resolve_annotations(config_.annotations, run, task_dir, "intent (previous_state ground_truth)");
    } catch (const std::invalid_argument& e) {
      throw sdk::Error(AURA_INVALID_ARGUMENT, e.what());
    }
    if (!file) return;  // no source: --check
    try {
      annotations_ = eval::load_annotations(file->string());
    } catch (const DiagnosticError& e) {
      std::string text;
      for (const auto& d : e.diagnostics()) text += "\nintent: " + d.to_string();
      throw sdk::Error(AURA_INVALID_ARGUMENT, text.substr(1));
    }
  }

  model::ImageOptions image_options() const { return {config_.image_max_side, config_.image_jpeg_quality}; }

  void add_to_window(const sdk::Frame& frame, double t) {
    WindowFrame f;
    f.t = t;
    f.url = model::jpeg_data_url(bgr_of(frame), image_options());
    f.hash = model::sha256_hex(f.url);
    window_.push_back(std::move(f));
    while (window_.size() > static_cast<std::size_t>(config_.window)) window_.pop_front();
  }

  nlohmann::json image_hashes() const {
    nlohmann::json out = nlohmann::json::array();
    if (!anchor_url_.empty()) out.push_back(anchor_hash_);
    for (const auto& f : window_) out.push_back(f.hash);
    return out;
  }

  // What the prompt says about the past: nothing, the monitor's own last belief, or the
  // annotations' ground truth at the frame's time.
  nlohmann::json previous_state(double t) const {
    switch (config_.previous_state) {
      case PreviousState::none: return nullptr;
      case PreviousState::self: return belief_.to_json();
      case PreviousState::ground_truth: {
        if (!annotations_) return nullptr;
        const eval::IntentGroundTruth gt = eval::intent_ground_truth(*annotations_, t);
        nlohmann::json j = {{"steps", nlohmann::json::object()}, {"current_action", gt.current_action},
                            {"next_action", gt.next_action}, {"state", gt.state}};
        for (const auto& s : task_.steps) j["steps"][s.id] = gt.steps.count(s.id) ? gt.steps.at(s.id) : "pending";
        return j;
      }
    }
    return nullptr;
  }

  std::map<std::string, std::string> prompt_values(const nlohmann::json& previous) const {
    std::string perception;
    if (config_.include_perception) {
      const nlohmann::json world = parse_json(host().read_world(), "read_world's answer");
      const nlohmann::json objects = world.value("objects", nlohmann::json::object());
      for (const auto& [id, o] : objects.items())
        if (o.is_object() && o.contains("location")) perception += "- " + id + ": " + o["location"].dump() + "\n";
      if (!perception.empty()) perception = "\nObject locations from the perception monitor:\n" + perception;
    }
    return {{"task", task_.name},
            {"sop", task_.sop},
            {"steps", describe_steps(task_)},
            {"state_schema", describe_state_schema(task_)},
            {"previous_state", previous.is_null() ? std::string("(none given)") : previous.dump()},
            {"perception", perception},
            {"frames", std::string(anchor_url_.empty() ? "" : "a workspace anchor image, then ") +
                           std::to_string(window_.size()) + " frame(s), oldest first, at t = " + times(window_) +
                           " s"}};
  }

  nlohmann::json build_request(const std::string& prompt) const {
    model::ChatRequest request;
    request.system(prompt);
    if (!anchor_url_.empty()) request.user("Workspace anchor image:").image_url(anchor_url_);
    request.text("The last " + std::to_string(window_.size()) + " frame(s), oldest first, at t = " + times(window_) +
                 " s:");
    for (const auto& f : window_) request.image_url(f.url);
    request.json_schema("intent_state", schema_);
    if (config_.max_tokens) request.max_tokens(*config_.max_tokens);
    nlohmann::json body = request.body();
    if (!config_.endpoint.empty()) body["x-aura-endpoint"] = config_.endpoint;
    return body;
  }

  IntentConfig config_;
  TaskModel task_;
  std::string template_;
  std::string anchor_url_, anchor_hash_;
  std::optional<eval::Annotations> annotations_;
  nlohmann::json schema_;
  Belief belief_;
  std::deque<WindowFrame> window_;
  std::optional<std::filesystem::path> log_path_;
  std::ofstream log_;
  std::uint64_t failures_ = 0;
};

}  // namespace aura::intent

AURA_PLUGIN(aura::intent::IntentMonitor)
