// The pose service client against a real local HTTP server whose answers depend on the
// pixels sent; failures become PoseServiceError naming the URL.
#include <catch2/catch.hpp>

#include <opencv2/core.hpp>

#include "auraplug/gesture/gesture_monitor.hpp"
#include "auraplug/pose/http_pose_client.hpp"
#include "pose_server.hpp"

using Catch::Matchers::Contains;

namespace {

aura::pose::ImageView view(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, static_cast<std::size_t>(m.step[0])};
}

}  // namespace

TEST_CASE("the HTTP pose client sends the frame and reads hands and bodies") {
  aura::test::PoseServer server;
  aura::pose::HttpPoseClient client({server.url(), 5.0, 85});
  cv::Mat bright(48, 64, CV_8UC3, cv::Scalar(200, 200, 200));
  bright.col(40).setTo(cv::Scalar(255, 255, 255));
  const auto m = client.request(view(bright), {"hands", "bodies"});
  REQUIRE(m.hands);
  REQUIRE(m.hands->size() == 1);
  CHECK(aura::gesture::classify((*m.hands)[0], {}) == aura::gesture::Gesture::open_palm);
  REQUIRE(m.bodies);
  CHECK((*m.bodies)[0].keypoints[0].x == Approx(40).margin(1));

  const cv::Mat dark(48, 64, CV_8UC3, cv::Scalar(10, 10, 10));
  const auto nobody = client.request(view(dark), {"hands"});
  REQUIRE(nobody.hands);
  CHECK(nobody.hands->empty());
  CHECK(server.requests() == 2);

  // A gesture monitor fed by the service's answers reaches Open_Palm after enter_frames.
  aura::gesture::GestureMonitor monitor(aura::gesture::parse_config({{"enter_frames", 2}}, nlohmann::json::object()));
  CHECK_FALSE(monitor.observe(client.request(view(bright), {"hands"}), 0.0));
  const auto patch = monitor.observe(client.request(view(bright), {"hands"}), 0.1);
  REQUIRE(patch);
  CHECK((*patch)["events"][0]["gesture"] == "Open_Palm");
}

TEST_CASE("service failures are PoseServiceError with the URL and the cause") {
  const cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(200, 200, 200));
  {
    aura::test::PoseServer server(aura::test::PoseServerMode::http_500);
    aura::pose::HttpPoseClient client({server.url(), 5.0, 80});
    CHECK_THROWS_WITH(client.request(view(frame), {"hands"}), Contains(server.url()) && Contains("HTTP 500"));
  }
  {
    aura::test::PoseServer server(aura::test::PoseServerMode::not_json);
    aura::pose::HttpPoseClient client({server.url(), 5.0, 80});
    CHECK_THROWS_AS(client.request(view(frame), {"hands"}), aura::pose::PoseServiceError);
  }
  std::string url;
  {
    aura::test::PoseServer gone;
    url = gone.url();
  }
  aura::pose::HttpPoseClient client({url, 2.0, 80});
  CHECK_THROWS_WITH(client.request(view(frame), {"hands"}), Contains(url));
}
