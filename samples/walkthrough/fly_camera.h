// walkthrough/fly_camera.h — the window's free camera: W/A/S/D move, Q/E
// down/up, Shift faster, arrow keys or left-drag turn.
#pragma once

#include <glm/glm.hpp>

#include "engine/present/window.h"

namespace walkthrough {

struct FlyCamera {
  glm::vec3 eye{0.0f};
  float yaw = 0.0f, pitch = 0.0f;
  float speed_scale = 1.0f;  ///< metres a second at normal speed, over 0.4 (the scene's size)

  /// Starts at `eye` looking at `look`.
  void start(const glm::vec3& from, const glm::vec3& look);
  /// The unit view direction.
  glm::vec3 forward() const;
  /// One frame of input (keys held, the mouse drag since the last call) over
  /// `dt` seconds.
  void step(rtm::engine::Window& window, float dt);
};

}  // namespace walkthrough
