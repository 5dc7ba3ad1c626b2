// walkthrough/camera.cpp — camera path and distance LOD (camera.h).
#include "camera.h"

#include <algorithm>
#include <cmath>

namespace walkthrough {

glm::vec3 spline(const std::vector<glm::vec3>& k, float u) {
  const int n = static_cast<int>(k.size());
  const float x = std::clamp(u, 0.0f, 1.0f) * static_cast<float>(n - 1);
  const int i = std::min(static_cast<int>(x), n - 2);
  const float t = x - static_cast<float>(i);
  auto at = [&](int j) { return k[static_cast<std::size_t>(std::clamp(j, 0, n - 1))]; };
  const glm::vec3 p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  const float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((2.0f * p1) + (-p0 + p2) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                 (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * t3);
}

constexpr float kMinLog2Level = -6.0f;  // level 1/64
constexpr float kLevelStep = 0.25f;     // quarter octaves

float distance_level(glm::vec3 center, float radius, float& log_level, bool& level_init, glm::vec3 eye, float fovy,
                     std::uint32_t height, float bias) {
  const float d = std::max(glm::length(eye - center), radius * 1.01f);
  const float half_h = 0.5f * static_cast<float>(height);
  const float r_px = std::tan(std::asin(radius / d)) / std::tan(fovy / 2) * half_h;
  const float r_full = 0.3f * static_cast<float>(height);
  float raw = 2.0f * std::log2(std::max(r_px, 1e-6f) / r_full) + bias;
  raw = std::clamp(raw, kMinLog2Level, 0.0f);
  const float q = std::round(raw / kLevelStep) * kLevelStep;
  if (!level_init || std::abs(raw - log_level) > 0.75f * kLevelStep) {
    log_level = q;
    level_init = true;
  }
  return std::exp2(log_level);
}

}  // namespace walkthrough
