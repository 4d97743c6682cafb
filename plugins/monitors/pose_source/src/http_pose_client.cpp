#include "aura/pose/http_pose_client.hpp"

#include <curl/curl.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace aura::pose {
namespace {

void global_init_once() {
  static const CURLcode code = curl_global_init(CURL_GLOBAL_DEFAULT);
  if (code != CURLE_OK) throw PoseServiceError(std::string("curl_global_init: ") + curl_easy_strerror(code));
}

std::size_t append_body(char* data, std::size_t size, std::size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

}  // namespace

std::string base64_encode(const std::string& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = (static_cast<unsigned>(static_cast<unsigned char>(bytes[i])) << 16) |
                   (static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 1])) << 8) |
                   static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 2]));
    for (int shift : {18, 12, 6, 0}) out += kAlphabet[(n >> shift) & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned n = static_cast<unsigned>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) n |= static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

struct HttpPoseClient::Impl {
  HttpSettings settings;
  CURL* curl = nullptr;
  curl_slist* headers = nullptr;
  std::string response;

  ~Impl() {
    if (headers) curl_slist_free_all(headers);
    if (curl) curl_easy_cleanup(curl);
  }
};

HttpPoseClient::HttpPoseClient(HttpSettings settings) : impl_(std::make_unique<Impl>()) {
  global_init_once();
  impl_->settings = std::move(settings);
  impl_->curl = curl_easy_init();
  if (!impl_->curl) throw PoseServiceError("curl_easy_init failed");
  impl_->headers = curl_slist_append(nullptr, "Content-Type: application/json");
  impl_->headers = curl_slist_append(impl_->headers, "Accept: application/json");
}

HttpPoseClient::~HttpPoseClient() = default;

const HttpSettings& HttpPoseClient::settings() const { return impl_->settings; }

PoseMessage HttpPoseClient::request(const ImageView& image, const std::vector<std::string>& want) {
  const HttpSettings& s = impl_->settings;
  const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data), image.stride);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, s.jpeg_quality});
  const nlohmann::json request = {
      {"image", {{"format", "jpeg"}, {"data", base64_encode(std::string(jpeg.begin(), jpeg.end()))}}},
      {"width", image.width},
      {"height", image.height},
      {"want", want}};
  const std::string body = request.dump();
  CURL* curl = impl_->curl;
  impl_->response.clear();
  curl_easy_reset(curl);
  curl_easy_setopt(curl, CURLOPT_URL, s.url.c_str());
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, impl_->headers);
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(s.timeout_s * 1000.0));
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, &append_body);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &impl_->response);
  const CURLcode code = curl_easy_perform(curl);
  if (code != CURLE_OK) throw PoseServiceError("pose service " + s.url + ": " + curl_easy_strerror(code));
  long status = 0;
  curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
  if (status != 200)
    throw PoseServiceError("pose service " + s.url + " answered HTTP " + std::to_string(status) + ": " +
                           impl_->response.substr(0, 200));
  try {
    return parse_pose_text(impl_->response, "pose service " + s.url);
  } catch (const PoseMessageError& e) {
    throw PoseServiceError(e.what());
  }
}

}  // namespace aura::pose
