// The segmentation service's wire format: base64, COCO RLE (array and compact string) and
// response decoding, including the errors a broken service must get.
#include <random>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "auraplug/perception/wire.hpp"

using namespace aura::perception;

TEST_CASE("base64 round-trips every length and rejects bad text") {
  std::mt19937 rng(7);
  for (std::size_t n = 0; n < 40; ++n) {
    std::string bytes(n, '\0');
    for (auto& b : bytes) b = static_cast<char>(rng() & 0xff);
    CHECK(base64_decode(base64_encode(bytes)) == bytes);
  }
  CHECK(base64_encode("Man") == "TWFu");
  CHECK(base64_encode("Ma") == "TWE=");
  CHECK(base64_encode("M") == "TQ==");
  CHECK_THROWS_AS(base64_decode("TWF"), ResponseError);
  CHECK_THROWS_AS(base64_decode("TW*u"), ResponseError);
  CHECK_THROWS_AS(base64_decode("T=Fu"), ResponseError);
}

TEST_CASE("COCO RLE: compact strings for hand-computed counts") {
  CHECK(rle_counts_to_string({3, 2, 1, 2}) == "3210");  // the 4th count is a delta against the 2nd
  CHECK(rle_counts_to_string({5, 10, 3, 1}) == "5:3G");  // 1 - 10 = -9: one sign-extended group
  CHECK(rle_counts_to_string({100}) == "T3");            // 100 = 4 + 3 * 32: two groups
  CHECK(rle_counts_from_string("3210") == std::vector<std::uint32_t>{3, 2, 1, 2});
  CHECK(rle_counts_from_string("5:3G") == std::vector<std::uint32_t>{5, 10, 3, 1});
  CHECK(rle_counts_from_string("T3") == std::vector<std::uint32_t>{100});
  CHECK_THROWS_AS(rle_counts_from_string("T"), ResponseError);        // ends inside a count
  CHECK_THROWS_AS(rle_counts_from_string("3 2"), ResponseError);      // outside the alphabet
  CHECK_THROWS_AS(rle_counts_from_string("1G"), ResponseError);       // negative run
  CHECK_THROWS_AS(rle_counts_from_string("ooooooo0"), ResponseError);  // longer than 35 bits
}

TEST_CASE("COCO RLE is column-major and round-trips random masks") {
  cv::Mat mask = cv::Mat::zeros(3, 4, CV_8UC1);
  mask.at<std::uint8_t>(0, 1) = 255;  // column 1, row 0: linear index 1*3 + 0 = 3
  mask.at<std::uint8_t>(1, 1) = 255;
  const Rle rle = rle_encode(mask);
  CHECK(rle.counts == std::vector<std::uint32_t>{3, 2, 7});
  CHECK(cv::countNonZero(rle_decode(rle) != mask) == 0);

  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    cv::Mat random(1 + static_cast<int>(rng() % 40), 1 + static_cast<int>(rng() % 40), CV_8UC1);
    cv::randu(random, 0, 2);
    random *= 255;
    const Rle encoded = rle_encode(random);
    Rle reparsed{encoded.height, encoded.width, rle_counts_from_string(rle_counts_to_string(encoded.counts))};
    CHECK(reparsed.counts == encoded.counts);
    CHECK(cv::countNonZero(rle_decode(reparsed) != random) == 0);
  }
  CHECK_THROWS_AS(rle_decode(Rle{3, 4, {3, 2}}), ResponseError);       // sums to 5, not 12
  CHECK_THROWS_AS(rle_decode(Rle{3, 4, {3, 2, 8}}), ResponseError);    // sums past 12
  CHECK_THROWS_AS(rle_decode(Rle{0, 4, {}}), ResponseError);
}

namespace {

cv::Mat two_boxes() {
  cv::Mat m = cv::Mat::zeros(48, 64, CV_8UC1);
  cv::rectangle(m, cv::Rect(10, 5, 12, 20), 255, cv::FILLED);
  return m;
}

std::string png_base64(const cv::Mat& m) {
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", m, bytes);
  return base64_encode(std::string(bytes.begin(), bytes.end()));
}

}  // namespace

TEST_CASE("responses decode RLE (string and array) and PNG (frame- and box-sized) masks") {
  const cv::Mat mask = two_boxes();
  const Rle rle = rle_encode(mask);
  const cv::Mat crop = mask(cv::Rect(10, 5, 12, 20)).clone();
  const nlohmann::json body = {
      {"detections",
       {{{"label", "bottle"}, {"score", 0.9}, {"mask", {{"format", "rle"}, {"size", {48, 64}}, {"counts", rle_counts_to_string(rle.counts)}}}},
        {{"label", "bottle"}, {"score", 0.8}, {"box", {10, 5, 12, 20}}, {"mask", {{"format", "rle"}, {"size", {48, 64}}, {"counts", rle.counts}}}},
        {{"label", "table"}, {"score", 0.7}, {"mask", {{"format", "png"}, {"data", png_base64(mask)}}}},
        {{"label", "table"}, {"score", 0.6}, {"box", {10, 5, 12, 20}}, {"mask", {{"format", "png"}, {"data", png_base64(crop)}}}},
        {{"label", "cup"}, {"score", 0.1}, {"mask", {{"format", "png"}, {"data", png_base64(mask)}}}}}}};
  const auto detections = decode_response(body.dump(), {64, 48}, 0.2);
  REQUIRE(detections.size() == 4);  // the cup is below min_score
  for (const auto& d : detections) {
    CHECK(d.mask.box == cv::Rect(10, 5, 12, 20));
    CHECK(d.area == 240);
    CHECK(d.centroid.x == Approx(15.5));
  }
  CHECK(detections[0].label == "bottle");
  CHECK(detections[3].score == Approx(0.6));
}

TEST_CASE("bad responses are refused with the JSON pointer of the problem") {
  auto error_of = [](const std::string& body) {
    try {
      decode_response(body, {64, 48}, 0.0);
    } catch (const ResponseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of("{"), Catch::Contains("not JSON"));
  // A number literal that overflows a double is nlohmann's out_of_range, not parse_error.
  CHECK_THAT(error_of(R"({"detections": [], "k": 4e4444})"), Catch::Contains("not JSON") && Catch::Contains("overflow"));
  CHECK_THAT(error_of("[]"), Catch::Contains("expected an object"));
  CHECK_THAT(error_of(R"({"detections": 3})"), Catch::Contains("/detections"));
  CHECK_THAT(error_of(R"({"detections": [{"score": 1, "mask": {}}]})"), Catch::Contains("/detections/0/label"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 2, "mask": {}}]})"), Catch::Contains("/detections/0/score"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "mask": {"format": "bmp"}}]})"),
             Catch::Contains("/detections/0/mask/format"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "mask": {"format": "rle", "size": [10, 10], "counts": []}}]})"),
             Catch::Contains("expected [48, 64]"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "mask": {"format": "rle", "size": [48, 64], "counts": [1, -2]}}]})"),
             Catch::Contains("/detections/0/mask/counts/1"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "mask": {"format": "rle", "size": [48, 64], "counts": "00"}}]})"),
             Catch::Contains("/detections/0/mask/counts"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "box": [1, 2, 3], "mask": {"format": "png", "data": ""}}]})"),
             Catch::Contains("/detections/0/box"));
  CHECK_THAT(error_of(R"({"detections": [{"label": "a", "score": 1, "mask": {"format": "png", "data": "AAAA"}}]})"),
             Catch::Contains("not a decodable PNG"));
}

TEST_CASE("requests carry a decodable JPEG of the frame and the prompts") {
  cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(10, 200, 30));
  const auto body = nlohmann::json::parse(encode_request(frame, {"table", "bottle"}, 90, 0.25));
  CHECK(body["prompts"] == nlohmann::json({"table", "bottle"}));
  CHECK(body["image"]["mime"] == "image/jpeg");
  CHECK(body["min_score"] == 0.25);
  const std::string jpeg = base64_decode(body["image"]["data"].get<std::string>());
  const cv::Mat decoded = cv::imdecode(cv::Mat(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<char*>(jpeg.data())),
                                       cv::IMREAD_COLOR);
  REQUIRE(decoded.size() == frame.size());
  CHECK(decoded.at<cv::Vec3b>(20, 20)[1] == Approx(200).margin(4));
}
