// Charts of response surfaces (jobs/analysis/prediction.h), in the chart model of jobs/charts/chart.h:
//   response  one parameter of the model against one swept axis: the design points as seed mean ±
//             seed standard deviation (error bars) and the surrogate mean ± 2σ (σ = sd of the
//             predicted parameter) along the axis, the other axes held at the centre of their range;
//             or, with a second axis, a colour map of the surrogate mean over both axes (others at the
//             centre) with the design points marked.
//   predict   the predicted R(t) per curve (passing classes, whole undersize) with its 95 % band, and
//             the DEM runs where the requested point is a design point.
// All user text (sweep, model, axis and parameter names) reaches gnuplot through gnuplot_string.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jobs/charts/chart.h"
#include "jobs/analysis/prediction.h"

namespace sievebench::jobs {

inline constexpr int kResponseLinePoints = 101;
inline constexpr int kResponseGridPoints = 41;

// std::invalid_argument naming the problem: unknown parameter, scope or axis.
Chart response_chart(const PredictionData& data, const ResponseModel& model, const std::string& param,
                     const std::string& scope, const std::string& x_axis, const std::string& y_axis);

Chart predict_chart(const PredictionData& data, const Prediction& prediction);

}  // namespace sievebench::jobs
