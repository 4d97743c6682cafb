#include <curl/curl.h>

#include "aura/perception/segmenter.hpp"
#include "aura/perception/wire.hpp"

namespace aura::perception {
namespace {

void global_init_once() {
  static const CURLcode code = curl_global_init(CURL_GLOBAL_DEFAULT);
  if (code != CURLE_OK) throw SegmentationError(std::string("curl_global_init: ") + curl_easy_strerror(code));
}

std::size_t append_body(char* data, std::size_t size, std::size_t count, void* user) {
  static_cast<std::string*>(user)->append(data, size * count);
  return size * count;
}

}  // namespace

struct HttpSegmenter::Impl {
  HttpSettings settings;
  CURL* curl = nullptr;
  curl_slist* headers = nullptr;
  std::string response;

  ~Impl() {
    if (headers) curl_slist_free_all(headers);
    if (curl) curl_easy_cleanup(curl);
  }
};

HttpSegmenter::HttpSegmenter(HttpSettings settings) : impl_(std::make_unique<Impl>()) {
  global_init_once();
  impl_->settings = std::move(settings);
  impl_->curl = curl_easy_init();
  if (!impl_->curl) throw SegmentationError("curl_easy_init failed");
  impl_->headers = curl_slist_append(nullptr, "Content-Type: application/json");
  impl_->headers = curl_slist_append(impl_->headers, "Accept: application/json");
}

HttpSegmenter::~HttpSegmenter() = default;

std::vector<Detection> HttpSegmenter::segment(const cv::Mat& bgr) {
  const HttpSettings& s = impl_->settings;
  const std::string body = encode_request(bgr, s.prompts, s.jpeg_quality, s.min_score);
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
  if (code != CURLE_OK)
    throw SegmentationError("segmentation service " + s.url + ": " + curl_easy_strerror(code));
  long status = 0;
  curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status);
  if (status != 200)
    throw SegmentationError("segmentation service " + s.url + " answered HTTP " + std::to_string(status) + ": " +
                            impl_->response.substr(0, 200));
  try {
    return decode_response(impl_->response, bgr.size(), s.min_score);
  } catch (const ResponseError& e) {
    throw SegmentationError("segmentation service " + s.url + " sent a bad response: " + e.what());
  }
}

}  // namespace aura::perception
