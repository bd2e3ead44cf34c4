// THE colour and line-style definitions of every chart kind (one place: a model, a verdict or a series
// index looks the same in every chart). Colour-blind safe:
//   * qualitative: Okabe & Ito (2008), "Color Universal Design", without yellow (#F0E442, too light on
//     white) and black (reserved for measured / simulated data points and the Pareto front);
//   * sequential: viridis (van der Walt & Smith 2015), perceptually uniform, readable in grey;
//   * verdicts: Okabe-Ito hues ordered so that "good" (blue / bluish green) and "bad" (vermillion,
//     reddish purple) never rely on a red-green contrast.
// Distinguishability beyond colour: series style i = colour i mod 7, dash type 1 + (i div 7) mod 4,
// point type from kPointTypes (so 9 nearly coincident model curves still differ in markers and dashes).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace sievebench::jobs {

inline constexpr std::string_view kSeriesColors[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00",
                                                     "#CC79A7", "#56B4E9", "#7F4F00"};
inline constexpr std::string_view kDataColor = "#000000";     // measured or simulated data
inline constexpr std::string_view kToleranceColor = "#D55E00";  // tolerance lines (vermillion)
inline constexpr std::string_view kMissingColor = "#BDBDBD";    // no data / not ranked

// gnuplot `set palette defined (...)` of viridis; `reversed` puts the yellow end at 0 (best rank 1).
std::string viridis_palette(bool reversed = false);

struct SeriesStyle {
  std::string color;  // "#RRGGBB"
  int dash_type = 1;  // gnuplot dt
  int point_type = 7; // gnuplot pt
};

// Style of series i (i >= 0), see above.
SeriesStyle series_style(std::size_t i);

// Style of a process model: series_style(registry index), unknown models after the registry.
SeriesStyle model_style(const std::string& model);

// gnuplot line/point options of a style: "lc rgb '#..' dt N pt N".
std::string style_options(const SeriesStyle& s);

}  // namespace sievebench::jobs
