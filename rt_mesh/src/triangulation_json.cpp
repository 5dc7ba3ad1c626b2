#include "rt_mesh/triangulation_json.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace rtm {

Result<Triangulation2> parse_triangulation_json(std::string_view text, std::string_view name) {
  const std::string where(name);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    return make_error(where + ": malformed JSON at byte " + std::to_string(e.byte));
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number too large for a double ("1e999").
    std::string what = e.what();
    if (const auto close = what.find("] "); close != std::string::npos) what = what.substr(close + 2);
    if (what.size() > 200) what = what.substr(0, 200) + "...";
    return make_error(where + ": malformed JSON: " + what);
  }
  if (!j.is_object()) return make_error(where + ": expected a JSON object with \"points\" and \"triangles\"");
  auto pts = j.find("points");
  auto tris = j.find("triangles");
  if (pts == j.end() || !pts->is_array()) return make_error(where + ": \"points\" missing or not an array");
  if (tris == j.end() || !tris->is_array()) return make_error(where + ": \"triangles\" missing or not an array");
  Triangulation2 t;
  t.points.reserve(pts->size());
  for (std::size_t i = 0; i < pts->size(); ++i) {
    const auto& p = (*pts)[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return make_error(where + ": points[" + std::to_string(i) + "]: expected [x, y]");
    const double x = p[0].get<double>(), y = p[1].get<double>();
    if (!std::isfinite(x) || !std::isfinite(y))
      return make_error(where + ": points[" + std::to_string(i) + "]: not finite");
    t.points.push_back({x, y});
  }
  t.triangles.reserve(tris->size());
  for (std::size_t f = 0; f < tris->size(); ++f) {
    const auto& tri = (*tris)[f];
    if (!tri.is_array() || tri.size() != 3)
      return make_error(where + ": triangles[" + std::to_string(f) + "]: expected [i, j, k]");
    Tri out{};
    for (int k = 0; k < 3; ++k) {
      const auto& v = tri[k];
      if (!v.is_number_integer() || (v.is_number_integer() && v.get<std::int64_t>() < 0) ||
          (v.is_number_unsigned() && v.get<std::uint64_t>() > 0xFFFFFFFFull))
        return make_error(where + ": triangles[" + std::to_string(f) + "][" + std::to_string(k) +
                          "]: expected a vertex index (non-negative integer)");
      const std::uint64_t idx = v.get<std::uint64_t>();
      if (idx >= t.points.size())
        return make_error(where + ": triangles[" + std::to_string(f) + "]: vertex index " + std::to_string(idx) +
                          " out of range (" + std::to_string(t.points.size()) + " points)");
      out[k] = static_cast<std::uint32_t>(idx);
    }
    t.triangles.push_back(out);
  }
  return t;
}

}  // namespace rtm
