#include "json_type_name.hpp"
#include "aura/model/chat_stream.hpp"

#include "aura/model/errors.hpp"

namespace aura::model {

void SseParser::feed(std::string_view bytes, const DataHandler& on_data) {
  std::size_t at = 0;
  if (skip_lf_ && !bytes.empty()) {
    if (bytes.front() == '\n') at = 1;
    skip_lf_ = false;
  }
  while (at < bytes.size()) {
    const std::size_t end = bytes.find_first_of("\r\n", at);
    if (end == std::string_view::npos) {
      line_.append(bytes.substr(at));
      return;
    }
    if (line_.empty()) {
      line(bytes.substr(at, end - at), on_data);
    } else {
      line_.append(bytes.substr(at, end - at));
      const std::string complete = std::move(line_);
      line_.clear();
      line(complete, on_data);
    }
    at = end + 1;
    if (bytes[end] == '\r') {
      if (at == bytes.size()) skip_lf_ = true;
      else if (bytes[at] == '\n') ++at;
    }
  }
}

void SseParser::line(std::string_view text, const DataHandler& on_data) {
  if (text.empty()) {
    if (has_data_) {
      has_data_ = false;
      const std::string data = std::move(data_);
      data_.clear();
      on_data(data);
    }
    return;
  }
  if (text.front() == ':') return;  // a comment, e.g. a keep-alive
  const std::size_t colon = text.find(':');
  const std::string_view field = text.substr(0, colon);
  if (field != "data") return;
  std::string_view value = colon == std::string_view::npos ? std::string_view() : text.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  if (has_data_) data_ += '\n';
  data_.append(value);
  has_data_ = true;
}

namespace {

using detail::type_name;

[[noreturn]] void bad_chunk(std::size_t chunk, const std::string& pointer, const std::string& message) {
  throw ModelError(ErrorKind::bad_response, "stream chunk " + std::to_string(chunk) + ": " + pointer + ": " + message);
}

}  // namespace

std::optional<std::string> StreamAssembler::add(std::string_view data) {
  const std::size_t chunk = ++chunks_;
  if (done_) bad_chunk(chunk, "/", "found data after [DONE], expected the end of the stream");
  if (data == "[DONE]") {
    done_ = true;
    return std::nullopt;
  }
  const nlohmann::json json = nlohmann::json::parse(data.begin(), data.end(), nullptr, false);
  if (json.is_discarded()) {
    std::string excerpt(data.substr(0, 120));
    for (char& c : excerpt) {
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    }
    bad_chunk(chunk, "/", "not valid JSON (" + std::to_string(data.size()) + " bytes, starting \"" + excerpt + "\")");
  }
  if (!json.is_object()) bad_chunk(chunk, "/", "found " + type_name(json) + ", expected a chat.completion.chunk object");
  if (const auto error = json.find("error"); error != json.end() && !error->is_null()) {
    std::string detail = error->is_object() && error->contains("message") && (*error)["message"].is_string()
                             ? (*error)["message"].get<std::string>()
                             : error->dump();
    if (detail.size() > 300) detail = detail.substr(0, 300) + "...";
    bad_chunk(chunk, "/error", "the endpoint reported an error mid-stream: " + detail);
  }
  if (id_.is_null() && json.contains("id")) id_ = json["id"];
  if (created_.is_null() && json.contains("created")) created_ = json["created"];
  if (model_.is_null() && json.contains("model")) model_ = json["model"];
  if (const auto usage = json.find("usage"); usage != json.end() && !usage->is_null()) {
    if (!usage->is_object()) bad_chunk(chunk, "/usage", "found " + type_name(*usage) + ", expected an object");
    usage_ = *usage;
  }
  const auto choices = json.find("choices");
  if (choices == json.end() || choices->is_null()) return std::nullopt;  // e.g. the usage chunk
  if (!choices->is_array()) bad_chunk(chunk, "/choices", "found " + type_name(*choices) + ", expected an array");
  std::optional<std::string> delta_text;
  for (std::size_t i = 0; i < choices->size(); ++i) {
    const nlohmann::json& choice = (*choices)[i];
    const std::string pointer = "/choices/" + std::to_string(i);
    if (!choice.is_object()) bad_chunk(chunk, pointer, "found " + type_name(choice) + ", expected an object");
    const auto index = choice.find("index");
    if (index != choice.end() && !index->is_number_integer())
      bad_chunk(chunk, pointer + "/index", "found " + type_name(*index) + ", expected an integer");
    if (index != choice.end() && index->get<long long>() != 0) continue;  // only the first choice is assembled
    if (const auto finish = choice.find("finish_reason"); finish != choice.end() && !finish->is_null()) {
      if (!finish->is_string())
        bad_chunk(chunk, pointer + "/finish_reason", "found " + type_name(*finish) + ", expected a string");
      finish_reason_ = *finish;
    }
    const auto delta = choice.find("delta");
    if (delta == choice.end() || delta->is_null()) continue;
    if (!delta->is_object()) bad_chunk(chunk, pointer + "/delta", "found " + type_name(*delta) + ", expected an object");
    const auto content = delta->find("content");
    if (content == delta->end() || content->is_null()) continue;
    if (!content->is_string())
      bad_chunk(chunk, pointer + "/delta/content", "found " + type_name(*content) + ", expected a string");
    const std::string& text = content->get_ref<const std::string&>();
    if (text.empty()) continue;
    content_ += text;
    delta_text = delta_text.value_or(std::string()) + text;
  }
  return delta_text;
}

nlohmann::json StreamAssembler::body() const {
  nlohmann::json out = {{"id", id_.is_null() ? nlohmann::json("") : id_},
                        {"object", "chat.completion"},
                        {"choices",
                         {{{"index", 0},
                           {"message", {{"role", "assistant"}, {"content", content_}}},
                           {"finish_reason", finish_reason_}}}}};
  if (!created_.is_null()) out["created"] = created_;
  if (!model_.is_null()) out["model"] = model_;
  if (!usage_.is_null()) out["usage"] = usage_;
  return out;
}

ChatResponse StreamAssembler::response() const {
  if (!done_) {
    throw ModelError(ErrorKind::bad_response, "stream: ended after " + std::to_string(chunks_) +
                                                  " chunks without \"data: [DONE]\" (the answer is incomplete)");
  }
  return parse_chat_response_json(body());
}

}  // namespace aura::model
