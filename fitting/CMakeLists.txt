# Process-model fitting: Ceres + Eigen only (no solver, SQL or JSON).
# model_registry.cpp is the only translation unit instantiating the autodiff model functors.
add_library(sievebench_fitting STATIC
  benchmark_stats.cpp
  curve.cpp
  fit.cpp
  fit_status.cpp
  least_squares.cpp
  logging.cpp
  model_registry.cpp
  select.cpp
  starts.cpp
  surrogate/gaussian_process.cpp
  surrogate/quadratic_surface.cpp)
add_library(sievebench::fitting ALIAS sievebench_fitting)
target_include_directories(sievebench_fitting PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench_fitting PUBLIC Ceres::ceres Eigen3::Eigen PRIVATE sievebench_warnings)
sievebench_build_speed(sievebench_fitting NO_UNITY <Eigen/Dense> <ceres/ceres.h>)
