// walkthrough/scene.cpp — reading the scene file (scene.h).
#include "scene.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace walkthrough {

namespace fs = std::filesystem;

void fail(const std::string& m) { throw Failure{m}; }

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

namespace {

glm::vec3 vec3_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where + ": must be an array of 3 numbers");
  glm::vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) fail(where + "[" + std::to_string(i) + "]: not a number");
    v[i] = j[i].get<float>();
    if (!std::isfinite(v[i])) fail(where + "[" + std::to_string(i) + "]: not finite");
  }
  return v;
}

float number_of(const nlohmann::json& o, const char* key, float def, const std::string& where) {
  if (!o.contains(key)) return def;
  if (!o[key].is_number()) fail(where + "." + key + ": not a number");
  const float v = o[key].get<float>();
  if (!std::isfinite(v)) fail(where + "." + key + ": not finite");
  return v;
}

std::string string_of(const nlohmann::json& o, const char* key, const std::string& def, const std::string& where) {
  if (!o.contains(key)) return def;
  if (!o[key].is_string()) fail(where + "." + key + ": not a string");
  return o[key].get<std::string>();
}

}  // namespace

SceneSpec load_scene(const fs::path& path, const fs::path& asset_dir) {
  std::ifstream in(path);
  if (!in) fail(path.string() + ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fail(path.string() + ": " + one_line(e.what()));
  }
  const std::string file = path.string();
  if (!j.is_object()) fail(file + ": the scene must be a JSON object");
  SceneSpec s;
  if (!j.contains("objects") || !j["objects"].is_array() || j["objects"].empty())
    fail(file + ": objects: must be a non-empty array");
  const fs::path base = asset_dir.empty() ? path.parent_path() : asset_dir;
  for (std::size_t i = 0; i < j["objects"].size(); ++i) {
    const auto& o = j["objects"][i];
    const std::string where = file + ": objects[" + std::to_string(i) + "]";
    if (!o.is_object()) fail(where + ": must be an object");
    ObjectSpec spec;
    const std::string asset = string_of(o, "asset", "", where);
    if (asset.empty()) fail(where + ".asset: missing");
    spec.asset = fs::path(asset).is_absolute() ? fs::path(asset) : base / asset;
    if (o.contains("position")) spec.position = vec3_of(o["position"], where + ".position");
    spec.radius = number_of(o, "radius", 1.0f, where);
    if (!(spec.radius > 0)) fail(where + ".radius: must be > 0");
    spec.yaw_degrees = number_of(o, "yaw_degrees", 0.0f, where);
    spec.squash_y = number_of(o, "squash_y", 1.0f, where);
    if (!(spec.squash_y > 0.0f && spec.squash_y <= 1.0f)) fail(where + ".squash_y: must be in (0, 1]");
    spec.lod = string_of(o, "lod", "screen", where);
    if (spec.lod != "screen" && spec.lod != "distance" && spec.lod != "fixed")
      fail(where + ".lod: must be \"screen\", \"distance\" or \"fixed\"");
    spec.level = number_of(o, "level", 1.0f, where);
    if (!(spec.level >= 0 && spec.level <= 1)) fail(where + ".level: must be in [0, 1]");
    spec.morph = string_of(o, "morph", "pingpong", where);
    if (spec.morph != "pingpong" && spec.morph != "fixed") fail(where + ".morph: must be \"pingpong\" or \"fixed\"");
    spec.t = number_of(o, "t", 0.0f, where);
    if (!(spec.t >= 0 && spec.t <= 1)) fail(where + ".t: must be in [0, 1]");
    spec.period = number_of(o, "period_frames", 0.0f, where);
    if (spec.period < 0) fail(where + ".period_frames: must be >= 0");
    s.objects.push_back(spec);
  }
  if (j.contains("camera")) {
    const auto& c = j["camera"];
    const std::string where = file + ": camera";
    if (!c.is_object()) fail(where + ": must be an object");
    s.fov_degrees = number_of(c, "fov_degrees", 45.0f, where);
    if (!(s.fov_degrees > 5 && s.fov_degrees < 170)) fail(where + ".fov_degrees: must be in (5, 170)");
    s.pixel_error = number_of(c, "pixel_error", 1.0f, where);
    if (!(s.pixel_error > 0 && s.pixel_error <= 1000)) fail(where + ".pixel_error: must be in (0, 1000]");
    if (c.contains("path")) {
      const auto& p = c["path"];
      if (!p.is_array() || p.size() < 2) fail(where + ".path: must be an array of at least 2 keyframes");
      for (std::size_t k = 0; k < p.size(); ++k) {
        const std::string kw = where + ".path[" + std::to_string(k) + "]";
        if (!p[k].is_object() || !p[k].contains("eye") || !p[k].contains("look"))
          fail(kw + ": must be {\"eye\": [x,y,z], \"look\": [x,y,z]}");
        s.eye.push_back(vec3_of(p[k]["eye"], kw + ".eye"));
        s.look.push_back(vec3_of(p[k]["look"], kw + ".look"));
        if (glm::length(s.eye.back() - s.look.back()) < 1e-6f) fail(kw + ": eye and look coincide");
      }
    }
  }
  return s;
}

}  // namespace walkthrough
