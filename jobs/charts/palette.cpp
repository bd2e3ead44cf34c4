#include "jobs/charts/palette.h"

#include <functional>
#include <iterator>

#include "fitting/model_registry.h"

namespace sievebench::jobs {

namespace {
// Filled / open markers that stay distinct at small sizes: circle, square, triangle, diamond,
// inverted triangle, then their open variants.
constexpr int kPointTypes[] = {7, 5, 9, 13, 11, 6, 4, 8, 12, 10};
}  // namespace

std::string viridis_palette(bool reversed) {
  // Five viridis stops; the reversed (rank) scale leaves out the darkest purple so that black cell
  // labels stay readable.
  static constexpr std::string_view kStops[] = {"#440154", "#3b528b", "#21918c", "#5ec962", "#fde725"};
  std::string out = "set palette defined (";
  // reversed: yellow first, ending at the second stop (darkest purple left out).
  const std::size_t n = reversed ? std::size(kStops) - 1 : std::size(kStops);
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ", ";
    const std::size_t k = reversed ? std::size(kStops) - 1 - i : i;
    out += std::to_string(i) + " '" + std::string(kStops[k]) + "'";
  }
  return out + ")";
}

SeriesStyle series_style(std::size_t i) {
  SeriesStyle s;
  s.color = std::string(kSeriesColors[i % std::size(kSeriesColors)]);
  s.dash_type = 1 + static_cast<int>((i / std::size(kSeriesColors)) % 4);
  s.point_type = kPointTypes[i % std::size(kPointTypes)];
  return s;
}

SeriesStyle model_style(const std::string& model) {
  const auto& reg = fitting::registry();
  for (std::size_t i = 0; i < reg.size(); ++i) {
    if (reg[i].name == model) return series_style(i);
  }
  return series_style(reg.size() + std::hash<std::string>{}(model) % 16);
}

std::string style_options(const SeriesStyle& s) {
  return "lc rgb '" + s.color + "' dt " + std::to_string(s.dash_type) + " pt " + std::to_string(s.point_type);
}

}  // namespace sievebench::jobs
