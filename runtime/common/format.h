// Numbers in error messages and labels: printf's %g with a given number of significant digits.
#pragma once

#include <cstdio>
#include <string>

namespace bipedlqr {

/// value as %.<significant_digits>g (default 9: enough to tell apart the values a user typed).
inline std::string format_number(double value, int significant_digits = 9) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.*g", significant_digits, value);
  return buffer;
}

}  // namespace bipedlqr
