// Numbers in error messages: 6 significant digits in the shorter of fixed and scientific form, so that
// small values such as a thickness of 3e-7 m do not print as 0.000000.
#pragma once

#include <sstream>
#include <string>

namespace demfe::membrane_fe {

inline std::string format_number(double value) {
  std::ostringstream s;
  s.precision(6);
  s << value;
  return s.str();
}

}  // namespace demfe::membrane_fe
