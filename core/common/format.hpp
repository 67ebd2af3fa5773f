#pragma once
// Numbers, durations and sizes in messages and summaries.
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace dpm {

// Six significant digits.
inline std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// "12.3 s", "4 min 7 s", "1 h 2 min".
inline std::string human_time(double s) {
  std::ostringstream o;
  if (s < 60) o << std::fixed << std::setprecision(1) << s << " s";
  else if (s < 3600) o << static_cast<int>(s / 60) << " min " << static_cast<int>(std::fmod(s, 60)) << " s";
  else o << static_cast<int>(s / 3600) << " h " << static_cast<int>(std::fmod(s, 3600) / 60) << " min";
  return o.str();
}

// "12.0 KiB", "3.4 MiB", "1.2 GiB".
inline std::string human_bytes(double b) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  if (b < 1024 * 1024) o << b / 1024 << " KiB";
  else if (b < 1024.0 * 1024 * 1024) o << b / (1024 * 1024) << " MiB";
  else o << b / (1024.0 * 1024 * 1024) << " GiB";
  return o.str();
}

}  // namespace dpm
