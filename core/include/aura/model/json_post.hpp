// aura/model/json_post.hpp -- JSON over HTTP POST to a local model service that is not a
// chat endpoint (the perception monitor's segmentation service, the pose service).
//
// One libcurl easy handle per poster, kept between calls so the connection is reused;
// "Content-Type: application/json" and "Accept: application/json"; a total timeout per
// call; no signals (safe on worker threads). Any HTTP status comes back to the caller, who
// knows what its service means by it; only a transport failure (refused, timed out, bad
// URL) throws JsonPostError, whose what() is curl's reason. Not thread-safe: one poster per
// calling thread (each monitor instance owns one).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace aura::model {

class JsonPostError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JsonPostReply {
  long status = 0;   // the HTTP status
  std::string body;  // the response body as received
};

class JsonPoster {
 public:
  JsonPoster();  // throws JsonPostError when libcurl cannot start
  ~JsonPoster();
  JsonPoster(const JsonPoster&) = delete;
  JsonPoster& operator=(const JsonPoster&) = delete;

  JsonPostReply post(const std::string& url, std::string_view body, double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aura::model
