add_library(sievebench_solver STATIC
  contact/collide.cpp
  contact/impact.cpp
  deck/deck_geometry.cpp
  deck/deck_motion.cpp
  engine.cpp
  integrate/dispatch.cpp
  insertion.cpp
  material.cpp
  neighbor/neighbor_list.cpp
  shape/mass_properties.cpp
  shape/rotor_symmetry.cpp
  shape/shape_library.cpp
  shape/shape_properties.cpp
  shape/sieve_size.cpp
  simulation.cpp
  size_distribution.cpp
  saved_state.cpp
  time_step.cpp
  validate.cpp
)
add_library(sievebench::solver ALIAS sievebench_solver)
target_include_directories(sievebench_solver PUBLIC ${PROJECT_SOURCE_DIR})
# OpenMP (GCC's libgomp) for the threaded force evaluation (docs/threading.md).
find_package(OpenMP REQUIRED)
target_link_libraries(sievebench_solver PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX sievebench_warnings)
sievebench_build_speed(sievebench_solver NO_UNITY <Eigen/Dense>)
