#include "aura/eval/plot.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/fmt.h>

namespace aura::eval {

namespace {

struct Colour {
  unsigned char r, g, b;
  std::string hex() const { return fmt::format("#{:02x}{:02x}{:02x}", r, g, b); }
};

// Twelve distinguishable colours; skills take them in sorted order.
constexpr Colour kPalette[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                               {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                               {188, 189, 34},  {23, 190, 207}, {57, 59, 121},   {173, 73, 74}};
constexpr Colour kInk{32, 32, 32};
constexpr Colour kGrid{210, 210, 210};
constexpr Colour kRowBackground{245, 245, 245};
constexpr Colour kBarText{255, 255, 255};

struct Rect {
  double x, y, w, h;
  Colour fill;
};
struct Line {
  double x1, y1, x2, y2;
  Colour colour;
};
enum class Anchor { start, middle, end };
struct Text {
  double x, y;  // baseline
  std::string text;
  double size;
  Anchor anchor;
  Colour fill = kInk;
};

struct Figure {
  double width = 1000.0;
  double height = 0.0;
  std::vector<Rect> backgrounds;  // drawn first: row bands, then the grid, then the bars
  std::vector<Line> grid;
  std::vector<Rect> rects;
  std::vector<Line> lines;
  std::vector<Text> texts;
};

double tick_step(double duration) {
  const double raw = duration / 10.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0})
    if (factor * magnitude >= raw) return factor * magnitude;
  return 10.0 * magnitude;
}

// A bar's in-bar label: the values of its arguments in key order ("red_zone red_cuboid_1"),
// "" for an event without parameters.
std::string argument_label(const Event& e) {
  if (!has_parameters(e)) return {};
  std::string out;
  for (const auto& [name, value] : e.parameters.items()) {
    if (!out.empty()) out += ' ';
    out += value.is_string() ? value.get<std::string>() : value.dump();
  }
  return out;
}

std::string tick_label(double t) {
  return std::abs(t - std::round(t)) < 1e-9 ? fmt::format("{:.0f}", t) : fmt::format("{:.1f}", t);
}

Figure layout(const std::vector<TimelineRow>& rows, const std::string& title) {
  Figure figure;
  constexpr double left = 190.0, right = 20.0, top = 44.0, row_height = 24.0, row_gap = 8.0;
  const double plot_width = figure.width - left - right;
  double duration = 0.0;
  std::set<std::string> skills;
  for (const auto& row : rows) {
    duration = std::max(duration, row.track.duration);
    for (const auto& e : row.track.events) skills.insert(e.skill);
  }
  if (duration <= 0.0) duration = 1.0;
  const auto x_of = [&](double t) { return left + plot_width * std::clamp(t, 0.0, duration) / duration; };
  std::map<std::string, Colour> colour_of;
  std::size_t index = 0;
  for (const auto& skill : skills) colour_of[skill] = kPalette[index++ % std::size(kPalette)];

  figure.texts.push_back({figure.width / 2.0, 26.0, title, 16.0, Anchor::middle});
  double y = top;
  for (const auto& row : rows) {
    figure.backgrounds.push_back({left, y, plot_width, row_height, kRowBackground});
    figure.texts.push_back({left - 8.0, y + row_height * 0.7, row.label, 13.0, Anchor::end});
    for (const auto& e : row.track.events) {
      const double x0 = x_of(e.start);
      const double x1 = x_of(e.end);
      if (x1 > x0) figure.rects.push_back({x0, y + 2.0, std::max(x1 - x0, 0.5), row_height - 4.0, colour_of[e.skill]});
      // Moves of one template share a colour; their arguments tell them apart, where they fit.
      constexpr double label_size = 10.0;
      const std::string label = argument_label(e);
      if (!label.empty() && 0.6 * label_size * static_cast<double>(label.size()) + 6.0 <= x1 - x0)
        figure.texts.push_back({x0 + 3.0, y + row_height * 0.68, label, label_size, Anchor::start, kBarText});
    }
    y += row_height + row_gap;
  }
  const double axis_y = y;
  figure.lines.push_back({left, axis_y, left + plot_width, axis_y, kInk});
  const double step = tick_step(duration);
  for (int k = 0; k * step <= duration + 1e-9; ++k) {
    const double t = k * step;
    figure.grid.push_back({x_of(t), top - 4.0, x_of(t), axis_y, kGrid});
    figure.lines.push_back({x_of(t), axis_y, x_of(t), axis_y + 5.0, kInk});
    figure.texts.push_back({x_of(t), axis_y + 19.0, tick_label(t), 11.0, Anchor::middle});
  }
  figure.texts.push_back({left + plot_width / 2.0, axis_y + 38.0, "time (s)", 12.0, Anchor::middle});
  // Legend: swatches in columns of equal width, wrapping.
  double legend_y = axis_y + 58.0;
  constexpr double column_width = 240.0;
  const auto columns = std::max<std::size_t>(1, static_cast<std::size_t>((figure.width - left) / column_width));
  std::size_t column = 0;
  for (const auto& skill : skills) {
    const double x = left + static_cast<double>(column) * column_width;
    figure.rects.push_back({x, legend_y - 11.0, 14.0, 14.0, colour_of[skill]});
    figure.texts.push_back({x + 20.0, legend_y, skill, 12.0, Anchor::start});
    if (++column == columns) {
      column = 0;
      legend_y += 22.0;
    }
  }
  if (column != 0) legend_y += 22.0;
  figure.height = legend_y + 10.0;
  return figure;
}

std::string escape_xml(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string svg_of(const Figure& figure) {
  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\" "
      "font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n",
      figure.width, figure.height, figure.width, figure.height);
  const auto svg_line = [](const Line& l) {
    return fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" stroke-width=\"1\"/>\n",
                       l.x1, l.y1, l.x2, l.y2, l.colour.hex());
  };
  const auto svg_rect = [](const Rect& r) {
    return fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\"/>\n", r.x, r.y,
                       r.w, r.h, r.fill.hex());
  };
  for (const auto& r : figure.backgrounds) out += svg_rect(r);
  for (const auto& l : figure.grid) out += svg_line(l);
  for (const auto& r : figure.rects) out += svg_rect(r);
  for (const auto& l : figure.lines) out += svg_line(l);
  for (const auto& t : figure.texts) {
    const char* anchor = t.anchor == Anchor::start ? "start" : t.anchor == Anchor::middle ? "middle" : "end";
    out += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"{:.0f}\" text-anchor=\"{}\" fill=\"{}\">{}</text>\n",
                       t.x, t.y, t.size, anchor, t.fill.hex(), escape_xml(t.text));
  }
  out += "</svg>\n";
  return out;
}

cv::Scalar bgr(const Colour& c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Mat raster_of(const Figure& figure) {
  cv::Mat image(static_cast<int>(std::ceil(figure.height)), static_cast<int>(figure.width), CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (const auto& r : figure.backgrounds)
    cv::rectangle(image, cv::Point2d(r.x, r.y), cv::Point2d(r.x + r.w, r.y + r.h), bgr(r.fill), cv::FILLED);
  for (const auto& l : figure.grid) cv::line(image, cv::Point2d(l.x1, l.y1), cv::Point2d(l.x2, l.y2), bgr(l.colour), 1);
  for (const auto& r : figure.rects)
    cv::rectangle(image, cv::Point2d(r.x, r.y), cv::Point2d(r.x + r.w, r.y + r.h), bgr(r.fill), cv::FILLED);
  for (const auto& l : figure.lines)
    cv::line(image, cv::Point2d(l.x1, l.y1), cv::Point2d(l.x2, l.y2), bgr(l.colour), 1, cv::LINE_AA);
  for (const auto& t : figure.texts) {
    const double scale = t.size / 30.0;
    int baseline = 0;
    const cv::Size size = cv::getTextSize(t.text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    double x = t.x;
    if (t.anchor == Anchor::middle) x -= size.width / 2.0;
    if (t.anchor == Anchor::end) x -= size.width;
    cv::putText(image, t.text, cv::Point(static_cast<int>(x), static_cast<int>(t.y)), cv::FONT_HERSHEY_SIMPLEX,
                scale, bgr(t.fill), 1, cv::LINE_AA);
  }
  return image;
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string render_timeline_svg(const std::vector<TimelineRow>& rows, const std::string& title) {
  return svg_of(layout(rows, title));
}

void write_timeline(const std::vector<TimelineRow>& rows, const std::string& title, const std::string& path) {
  if (ends_with(path, ".svg")) {
    std::ofstream out(path, std::ios::binary);
    out << render_timeline_svg(rows, title);
    if (!out) throw std::runtime_error(path + ": cannot write file");
    return;
  }
  if (ends_with(path, ".png")) {
    bool written = false;
    try {
      written = cv::imwrite(path, raster_of(layout(rows, title)));
    } catch (const cv::Exception& error) {
      throw std::runtime_error(path + ": cannot write PNG file: " + error.what());
    }
    if (!written) throw std::runtime_error(path + ": cannot write PNG file");
    return;
  }
  throw std::runtime_error(path + ": unsupported figure format, expected a .svg or .png file name");
}

}  // namespace aura::eval
