// tools: `overcast report --play STATS.json`, overcast play's per-frame stats read back for the
// chart (tools_report.cpp play_chart_from_stats). A chart, when one comes out, has two panels of
// series as long as the frames, and renders; a refusal names the file.
#include <string>

#include "fuzz_common.hpp"
#include "tools_report.hpp"
#include "tools_svg.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace overcast;
  const std::string_view text = fuzz::as_text(data, size);
  auto chart = tools::play_chart_from_stats(text, "stats.json");
  if (!chart) {
    OVERCAST_FUZZ_CHECK(chart.error().message.find("stats.json") != std::string::npos);
    return 0;
  }
  OVERCAST_FUZZ_CHECK(chart->panels.size() == 2);
  const std::size_t frames = chart->panels[0].series.at(0).values.size();
  OVERCAST_FUZZ_CHECK(frames > 0);
  for (const auto& panel : chart->panels)
    for (const auto& series : panel.series) OVERCAST_FUZZ_CHECK(series.values.size() == frames);
  if (frames <= 4096) {
    const std::string svg = tools::render_play_svg(*chart);
    OVERCAST_FUZZ_CHECK(svg.find("</svg>") != std::string::npos);
  }
  return 0;
}
