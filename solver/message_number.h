// A number as it appears in a validation message: 6 significant digits, as `std::ostream` writes it
// (e.g. "0.0045", "1e+06"). For people reading an error, not for round trips (use jobs/io for those).
#pragma once

#include <sstream>
#include <string>

namespace sievebench::solver {

inline std::string message_number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace sievebench::solver
