#pragma once
// Numbers as text with a chosen number of significant digits ("%.*g"): six for a person (map
// metadata, messages), seventeen to keep every bit of a double (checkpoints).
#include <cstdio>
#include <string>

namespace focustune {

inline std::string number_text(double v, int significant_digits = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
  return buf;
}

}  // namespace focustune
