// bench_mesh.h — small mesh measures the benchmark tools share.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "rt_mesh/core/math.h"

namespace bench {

/// Length of the bounding-box diagonal of the points (0 for none).
inline double bounding_diagonal(const std::vector<rtm::Vec3>& p) {
  if (p.empty()) return 0;
  rtm::Vec3 lo = p.front(), hi = p.front();
  for (const rtm::Vec3& q : p) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  return rtm::distance(hi, lo);
}

/// "0.1,0.25,0.5" -> {0.1, 0.25, 0.5} (stops at the first non-number).
inline std::vector<double> parse_list(const char* s) {
  std::vector<double> out;
  for (const char* c = s; *c;) {
    char* end = nullptr;
    out.push_back(std::strtod(c, &end));
    if (end == c) break;
    c = *end == ',' ? end + 1 : end;
  }
  return out;
}

}  // namespace bench
