// A study's results as markdown tables and the latency plot (aura/eval/study.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/fmt.h>

#include "aura/eval/study.hpp"

namespace aura::eval {

namespace {

std::string cell_text(const StudyCell& c) {
  switch (c.status) {
    case StudyCell::Status::ok: return fmt::format("{:.3f}", c.a_score);
    case StudyCell::Status::not_applicable: return "n/a";
    case StudyCell::Status::skipped: return "skipped";
    case StudyCell::Status::failed: return "failed";
  }
  return "?";
}

// The mean A-Score of the cells that ran, and how many did.
std::pair<double, std::size_t> mean_of(const StudyRow& row) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& c : row.cells)
    if (c.status == StudyCell::Status::ok) {
      sum += c.a_score;
      ++n;
    }
  return {n > 0 ? sum / static_cast<double>(n) : 0.0, n};
}

std::string mean_text(const StudyRow& row) {
  const auto [mean, n] = mean_of(row);
  if (n == 0) return "-";
  if (n == row.cells.size()) return fmt::format("**{:.3f}**", mean);
  return fmt::format("{:.3f} ({} of {})", mean, n, row.cells.size());
}

std::string row_label(const StudyTable& table, const StudyRow& row) {
  if (table.kind == StudyTable::Kind::latency) return fmt::format("| {} | {:g} s |", to_string(row.intent), row.latency_s);
  return fmt::format("| {} | {} | {} |", to_string(row.intent), to_string(row.memory), row.perception ? "on" : "off");
}

// Every reason once, with the rows it applies to ("perception/self/on"), each followed by
// the episodes it applies to when that is not all of them.
std::string notes(const Study& study, const StudyTableResult& result) {
  std::vector<std::pair<std::string, std::vector<std::string>>> reasons;
  for (const auto& row : result.rows) {
    std::vector<std::pair<std::string, std::vector<std::string>>> here;  // reason -> episodes, in this row
    for (std::size_t e = 0; e < row.cells.size(); ++e) {
      const auto& c = row.cells[e];
      if (c.status == StudyCell::Status::ok) continue;
      const std::string key = fmt::format("{}: {}", cell_text(c), c.reason);
      auto it = std::find_if(here.begin(), here.end(), [&](const auto& r) { return r.first == key; });
      if (it == here.end()) here.push_back({key, {study.episodes[e].name}});
      else it->second.push_back(study.episodes[e].name);
    }
    for (const auto& entry : here) {
      const std::string& key = entry.first;  // not a structured binding: clang 14's lambdas cannot capture those
      const auto& episodes = entry.second;
      std::string where = to_string(row.intent);
      if (result.table->kind == StudyTable::Kind::latency) where += fmt::format(" {:g} s", row.latency_s);
      else where += fmt::format("/{}/{}", to_string(row.memory), row.perception ? "on" : "off");
      if (episodes.size() < row.cells.size()) {
        where += " on";
        for (const auto& e : episodes) where.append(" ").append(e);
      }
      auto it = std::find_if(reasons.begin(), reasons.end(), [&](const auto& r) { return r.first == key; });
      if (it == reasons.end()) reasons.push_back({key, {where}});
      else it->second.push_back(where);
    }
  }
  std::string out;
  for (const auto& [reason, where] : reasons) {
    out += fmt::format("- {}: ", reason);
    for (std::size_t i = 0; i < where.size(); ++i) out.append(i > 0 ? ", " : "").append(where[i]);
    out += "\n";
  }
  return out;
}

}  // namespace

std::string format_study_table(const Study& study, const StudyTableResult& result) {
  const StudyTable& table = *result.table;
  const bool latency = table.kind == StudyTable::Kind::latency;
  std::string out = fmt::format("### {}\n\n", table.title);
  out += latency ? "| Intent source | Latency |" : "| Intent source | Previous state | Perception |";
  for (const auto& e : study.episodes) out += fmt::format(" {} |", e.name);
  out += " Mean |\n";
  out += latency ? "|---|---|" : "|---|---|---|";
  for (std::size_t i = 0; i <= study.episodes.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : result.rows) {
    out += row_label(table, row);
    for (const auto& c : row.cells) out += fmt::format(" {} |", cell_text(c));
    out += fmt::format(" {} |\n", mean_text(row));
  }
  const std::string why = notes(study, result);
  if (!why.empty()) out.append("\n").append(why);
  return out;
}

void write_latency_plot(const Study& study, const StudyTableResult& result, const std::string& path) {
  const StudyTable& table = *result.table;
  // One series per intent source: (latency, mean A-Score) where every episode ran.
  // The legend says over how many episodes a line is averaged when not all of them.
  std::vector<std::pair<std::string, std::vector<cv::Point2d>>> series;
  for (IntentSource source : table.intent) {
    std::vector<cv::Point2d> points;
    std::size_t ran = 0;
    for (const auto& row : result.rows) {
      const auto [mean, n] = mean_of(row);
      if (row.intent == source && n > 0) {
        points.emplace_back(row.latency_s, mean);
        ran = std::max(ran, n);
      }
    }
    if (points.empty()) continue;
    std::string label = to_string(source);
    if (ran < study.episodes.size()) label += fmt::format(" ({} of {})", ran, study.episodes.size());
    series.emplace_back(std::move(label), std::move(points));
  }
  const double max_latency = table.latency_s.empty() ? 1.0 : std::max(1.0, *std::max_element(table.latency_s.begin(), table.latency_s.end()));
  const int width = 760, height = 440, left = 60, right = 190, top = 56, bottom = 54;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto at = [&](double latency, double score) {
    return cv::Point(left + static_cast<int>(std::lround(latency / max_latency * plot_w)),
                     top + static_cast<int>(std::lround((1.0 - score) * plot_h)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  const auto text = [&](const std::string& s, cv::Point p, double scale = 0.45) {
    cv::putText(image, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, black, 1, cv::LINE_AA);
  };
  for (int k = 0; k <= 10; k += 2) {
    const double score = k / 10.0;
    cv::line(image, at(0, score), at(max_latency, score), grey, 1);
    text(fmt::format("{:.1f}", score), at(0, score) + cv::Point(-40, 5));
  }
  for (double l : table.latency_s) {
    cv::line(image, at(l, 0), at(l, 1), grey, 1);
    text(fmt::format("{:g}", l), at(l, 0) + cv::Point(-6, 20));
  }
  cv::rectangle(image, at(0, 1), at(max_latency, 0), black, 1);
  text(table.title.size() > 80 ? table.title.substr(0, 77) + "..." : table.title, cv::Point(10, 22), 0.42);
  text("intent monitor latency per call (s)", cv::Point(left + plot_w / 2 - 130, height - 12));
  text("A-Score (mean of the episodes)", cv::Point(10, top - 14));
  static const cv::Scalar palette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}};
  for (std::size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar colour = palette[s % 4];
    const auto& points = series[s].second;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const cv::Point p = at(points[i].x, points[i].y);
      cv::circle(image, p, 4, colour, cv::FILLED, cv::LINE_AA);
      if (i > 0) cv::line(image, at(points[i - 1].x, points[i - 1].y), p, colour, 2, cv::LINE_AA);
    }
    const cv::Point key(left + plot_w + 20, top + 20 + static_cast<int>(s) * 24);
    cv::line(image, key, key + cv::Point(24, 0), colour, 2, cv::LINE_AA);
    text(series[s].first, key + cv::Point(32, 5), 0.42);
  }
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& error) {
    throw std::runtime_error(path + ": cannot write the plot: " + error.what());
  }
  if (!written) throw std::runtime_error(path + ": cannot write the plot");
}

}  // namespace aura::eval
