#include "auraplug/perception/wire.hpp"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "aura/model/codec.hpp"

namespace aura::perception {
namespace {

constexpr std::int64_t kMaxMaskPixels = std::int64_t{16384} * 16384;

std::string type_of(const nlohmann::json& j) { return j.type_name(); }

}  // namespace

std::string base64_encode(std::string_view bytes) { return model::base64_encode(bytes); }

std::string base64_decode(std::string_view text) {
  const auto bytes = model::base64_decode(text);
  if (!bytes)
    throw ResponseError("", "found " + std::to_string(text.size()) +
                                " characters that are not padded standard base64 (RFC 4648, no whitespace)");
  return std::string(bytes->begin(), bytes->end());
}

Rle rle_encode(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  Rle rle{mask.rows, mask.cols, {}};
  cv::Mat columns = mask.t();  // row r of `columns` is column r of the mask
  std::uint8_t current = 0;
  std::uint32_t run = 0;
  for (int r = 0; r < columns.rows; ++r) {
    const std::uint8_t* p = columns.ptr<std::uint8_t>(r);
    for (int c = 0; c < columns.cols; ++c) {
      const std::uint8_t bit = p[c] ? 1 : 0;
      if (bit != current) {
        rle.counts.push_back(run);
        run = 0;
        current = bit;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat rle_decode(const Rle& rle) {
  if (rle.height <= 0 || rle.width <= 0 || std::int64_t(rle.height) * rle.width > kMaxMaskPixels)
    throw ResponseError("", "RLE size " + std::to_string(rle.height) + "x" + std::to_string(rle.width) +
                                " is out of range, expected positive and at most 16384x16384");
  const std::int64_t total = std::int64_t(rle.height) * rle.width;
  std::int64_t sum = 0;
  for (std::uint32_t run : rle.counts) {
    sum += run;
    if (sum > total) break;
  }
  if (sum != total)
    throw ResponseError("", "RLE runs sum to " + std::to_string(sum) + (sum > total ? "+" : "") + ", expected " +
                                std::to_string(total) + " (height*width)");
  cv::Mat columns(rle.width, rle.height, CV_8UC1);  // filled in column-major order of the mask
  std::uint8_t* out = columns.ptr<std::uint8_t>(0);  // freshly allocated: continuous
  std::int64_t at = 0;
  std::uint8_t value = 0;
  for (std::uint32_t run : rle.counts) {
    std::fill(out + at, out + at + run, value);
    at += run;
    value = value ? 0 : 255;
  }
  return columns.t();
}

std::string rle_counts_to_string(const std::vector<std::uint32_t>& counts) {
  std::string out;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    std::int64_t x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      std::int64_t c = x & 0x1f;
      x >>= 5;  // arithmetic: keeps the sign of a negative delta
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      out += static_cast<char>(c + 48);
    }
  }
  return out;
}

std::vector<std::uint32_t> rle_counts_from_string(std::string_view text) {
  std::vector<std::uint32_t> counts;
  std::size_t p = 0;
  while (p < text.size()) {
    std::int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size())
        throw ResponseError("", "RLE string ends inside a count at offset " + std::to_string(p));
      const int c = static_cast<unsigned char>(text[p]) - 48;
      if (c < 0 || c > 63)
        throw ResponseError("", "RLE string has character '" + std::string(1, text[p]) + "' at offset " +
                                    std::to_string(p) + ", expected '0'..'o'");
      if (k >= 7) throw ResponseError("", "RLE count at offset " + std::to_string(p) + " is longer than 35 bits");
      x |= std::int64_t(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x -= std::int64_t{1} << (5 * k);  // sign-extend the last group
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    if (x < 0 || x > std::numeric_limits<std::uint32_t>::max())
      throw ResponseError("", "RLE count #" + std::to_string(counts.size()) + " decodes to " + std::to_string(x) +
                                  ", expected 0..4294967295");
    counts.push_back(static_cast<std::uint32_t>(x));
  }
  return counts;
}

std::string encode_request(const cv::Mat& bgr, const std::vector<std::string>& prompts, int jpeg_quality,
                           double min_score) {
  std::vector<std::uint8_t> jpeg;
  if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality}))
    throw std::runtime_error("JPEG encoding of a " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                             " frame failed");
  nlohmann::json body = {
      {"image", {{"mime", "image/jpeg"}, {"width", bgr.cols}, {"height", bgr.rows},
                 {"data", base64_encode(std::string_view(reinterpret_cast<const char*>(jpeg.data()), jpeg.size()))}}},
      {"prompts", prompts},
      {"min_score", min_score}};
  return body.dump();
}

namespace {

cv::Mat decode_mask(const nlohmann::json& mask, const std::string& at, cv::Size frame, const nlohmann::json& det) {
  if (!mask.is_object()) throw ResponseError(at, "found " + type_of(mask) + ", expected an object");
  if (!mask.contains("format") || !mask["format"].is_string())
    throw ResponseError(at + "/format", "missing or not a string, expected \"rle\" or \"png\"");
  const std::string format = mask["format"].get<std::string>();
  cv::Mat full = cv::Mat::zeros(frame, CV_8UC1);
  if (format == "rle") {
    if (!mask.contains("size") || !mask["size"].is_array() || mask["size"].size() != 2 ||
        !mask["size"][0].is_number_integer() || !mask["size"][1].is_number_integer())
      throw ResponseError(at + "/size", "missing or malformed, expected [height, width]");
    const auto h = mask["size"][0].get<std::int64_t>();
    const auto w = mask["size"][1].get<std::int64_t>();
    if (h != frame.height || w != frame.width)
      throw ResponseError(at + "/size", "found [" + std::to_string(h) + ", " + std::to_string(w) + "], expected [" +
                                            std::to_string(frame.height) + ", " + std::to_string(frame.width) +
                                            "] (the frame size)");
    Rle rle{frame.height, frame.width, {}};
    if (!mask.contains("counts")) throw ResponseError(at + "/counts", "missing, expected a string or an array");
    const auto& counts = mask["counts"];
    try {
      if (counts.is_string()) {
        rle.counts = rle_counts_from_string(counts.get_ref<const std::string&>());
      } else if (counts.is_array()) {
        for (std::size_t i = 0; i < counts.size(); ++i) {
          const auto& n = counts[i];
          if (!n.is_number_integer() || n.get<std::int64_t>() < 0 ||
              n.get<std::int64_t>() > std::numeric_limits<std::uint32_t>::max())
            throw ResponseError("/" + std::to_string(i), "found " + n.dump() + ", expected a non-negative run length");
          rle.counts.push_back(n.get<std::uint32_t>());
        }
      } else {
        throw ResponseError("", "found " + type_of(counts) + ", expected a string or an array");
      }
      return rle_decode(rle);
    } catch (const ResponseError& e) {
      throw ResponseError(at + "/counts" + e.pointer(), std::string(e.what()).substr(e.pointer().empty() ? 0 : e.pointer().size() + 2));
    }
  }
  if (format == "png") {
    if (!mask.contains("data") || !mask["data"].is_string())
      throw ResponseError(at + "/data", "missing or not a string, expected base64 PNG");
    std::string bytes;
    try {
      bytes = base64_decode(mask["data"].get_ref<const std::string&>());
    } catch (const ResponseError& e) {
      throw ResponseError(at + "/data", e.what());
    }
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data());
    cv::Mat png = bytes.empty() ? cv::Mat() : cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
    if (png.empty()) throw ResponseError(at + "/data", "is not a decodable PNG image");
    if (png.size() == frame) return png != 0;
    if (!det.contains("box"))
      throw ResponseError(at + "/data", "PNG is " + std::to_string(png.cols) + "x" + std::to_string(png.rows) +
                                            " and there is no box, expected the frame size " +
                                            std::to_string(frame.width) + "x" + std::to_string(frame.height));
    const auto& box = det["box"];
    const cv::Rect placed(static_cast<int>(box[0].get<double>()), static_cast<int>(box[1].get<double>()), png.cols,
                          png.rows);
    if (static_cast<int>(box[2].get<double>()) != png.cols || static_cast<int>(box[3].get<double>()) != png.rows)
      throw ResponseError(at + "/data", "PNG is " + std::to_string(png.cols) + "x" + std::to_string(png.rows) +
                                            ", expected the frame size or the box size");
    const cv::Rect visible = placed & cv::Rect(cv::Point(0, 0), frame);
    if (visible.area() > 0) {
      const cv::Mat bits = png(visible - placed.tl()) != 0;
      bits.copyTo(full(visible));
    }
    return full;
  }
  throw ResponseError(at + "/format", "found \"" + format + "\", expected \"rle\" or \"png\"");
}

void check_box(const nlohmann::json& det, const std::string& at) {
  if (!det.contains("box")) return;
  const auto& box = det["box"];
  if (!box.is_array() || box.size() != 4)
    throw ResponseError(at + "/box", "found " + box.dump() + ", expected [x, y, w, h]");
  for (std::size_t i = 0; i < 4; ++i) {
    if (!box[i].is_number() || !std::isfinite(box[i].get<double>()) || std::abs(box[i].get<double>()) > 1e6 ||
        (i >= 2 && box[i].get<double>() < 0))
      throw ResponseError(at + "/box/" + std::to_string(i), "found " + box[i].dump() +
                                                                 ", expected a finite number (w, h non-negative)");
  }
}

}  // namespace

std::vector<Detection> decode_response(std::string_view body, cv::Size frame_size, double min_score) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(body);
  } catch (const nlohmann::json::exception& e) {
    throw ResponseError("", std::string("response is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw ResponseError("", "found " + type_of(j) + ", expected an object with \"detections\"");
  if (!j.contains("detections") || !j["detections"].is_array())
    throw ResponseError("/detections", "missing or not an array");
  std::vector<Detection> out;
  const auto& detections = j["detections"];
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const std::string at = "/detections/" + std::to_string(i);
    const auto& det = detections[i];
    if (!det.is_object()) throw ResponseError(at, "found " + type_of(det) + ", expected an object");
    if (!det.contains("label") || !det["label"].is_string())
      throw ResponseError(at + "/label", "missing or not a string");
    if (!det.contains("score") || !det["score"].is_number() || !(det["score"].get<double>() >= 0.0) ||
        det["score"].get<double>() > 1.0)
      throw ResponseError(at + "/score", "missing or out of range, expected a number in [0, 1]");
    check_box(det, at);
    if (!det.contains("mask")) throw ResponseError(at + "/mask", "missing, expected {\"format\": \"rle\"|\"png\", ...}");
    const cv::Mat full = decode_mask(det["mask"], at + "/mask", frame_size, det);
    const double score = det["score"].get<double>();
    if (score < min_score) continue;
    Detection d;
    d.label = det["label"].get<std::string>();
    d.score = score;
    d.mask = crop_to_content(full);
    if (finish_detection(d)) out.push_back(std::move(d));
  }
  return out;
}

}  // namespace aura::perception
