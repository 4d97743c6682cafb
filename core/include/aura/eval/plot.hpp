// aura/eval/plot.hpp -- timeline figures (paper Figures 15, 18, 20): one row per track,
// each interval a bar coloured by skill, with a time axis and a legend. A bar whose event has
// parameters (a template's moves) carries their values as a label where it fits.
//
// The figure is laid out once as plain shapes; write_svg emits them as SVG text (our own
// writer), write_png rasterises the same shapes with OpenCV. Colours are assigned to skills
// in sorted order from a fixed palette, so the same inputs give byte-identical SVG.
#pragma once

#include <string>
#include <vector>

#include "aura/eval/track.hpp"

namespace aura::eval {

struct TimelineRow {
  std::string label;  // e.g. "GT", a file name, an adversary name
  Track track;
};

std::string render_timeline_svg(const std::vector<TimelineRow>& rows, const std::string& title);

// Writes .svg or .png according to the extension; throws std::runtime_error otherwise or
// when the file cannot be written.
void write_timeline(const std::vector<TimelineRow>& rows, const std::string& title,
                    const std::string& path);

}  // namespace aura::eval
