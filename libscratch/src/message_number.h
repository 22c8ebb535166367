// A number as the library's messages print it: nine significant digits (%.9g).
#pragma once

#include <cstdio>
#include <string>

namespace scratch::detail {

inline std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace scratch::detail
