// The JSON inputs (asset/json.h): the regularize triangulation and morph pairs.
#include "rt_mesh/asset/json.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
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

Result<std::vector<MorphPair>> parse_pairs_json(std::string_view text, std::string_view name) {
  const std::string F(name);
  auto str = [](std::size_t v) { return std::to_string(v); };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const std::exception& e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    return make_error(F + ": not valid JSON (" + msg + ")");
  }
  if (!j.is_object() || !j.contains("pairs") || !j["pairs"].is_array())
    return make_error(F + ": expected an object with a \"pairs\" array");
  std::vector<MorphPair> out;
  for (std::size_t i = 0; i < j["pairs"].size(); ++i) {
    const auto& p = j["pairs"][i];
    MorphPair mp;
    for (const auto& [key, dst] : {std::pair{"source", &mp.source}, std::pair{"destination", &mp.destination}}) {
      if (!p.is_object() || !p.contains(key) || !p[key].is_array() || p[key].size() != 3)
        return make_error(F + ": pairs[" + str(i) + "]." + key + ": expected [x, y, z]");
      double v[3];
      for (int k = 0; k < 3; ++k) {
        if (!p[key][k].is_number() || !std::isfinite(p[key][k].get<double>()))
          return make_error(F + ": pairs[" + str(i) + "]." + key + "[" + str(k) + "]: not a finite number");
        v[k] = p[key][k].get<double>();
      }
      *dst = {v[0], v[1], v[2]};
    }
    out.push_back(mp);
  }
  if (out.size() < 2) return make_error(F + ": at least 2 pairs are needed, got " + str(out.size()));
  return out;
}

Result<std::vector<MorphPair>> load_pairs(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string() + ": cannot open");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_pairs_json(text, path.string());
}

}  // namespace rtm
