// walkthrough/camera.h — the camera path and the LOD level from camera
// distance (main.cpp's header comment has the rule).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace walkthrough {

/// Catmull-Rom through keyframes, u in [0, 1], uniform time per segment.
glm::vec3 spline(const std::vector<glm::vec3>& keys, float u);

/// The LOD level of an object (bounding sphere `center`, `radius`) for this
/// camera: level = 2^bias (r / r_full)^2 from its projected radius r,
/// clamped to [1/64, 1], quantized to quarter octaves with hysteresis
/// (`log_level`, `level_init`: the object's state between frames).
float distance_level(glm::vec3 center, float radius, float& log_level, bool& level_init, glm::vec3 eye, float fovy,
                     std::uint32_t height, float bias);

}  // namespace walkthrough
