// The window's free camera (fly_camera.h).
#include "fly_camera.h"

#include <algorithm>
#include <cmath>

namespace walkthrough {

using rtm::engine::Key;

void FlyCamera::start(const glm::vec3& from, const glm::vec3& look) {
  eye = from;
  const glm::vec3 d = glm::normalize(look - from);
  yaw = std::atan2(d.x, -d.z), pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
}

glm::vec3 FlyCamera::forward() const {
  return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
}

void FlyCamera::step(rtm::engine::Window& window, float dt) {
  const glm::vec2 drag = window.take_mouse_drag();
  const float turn = 1.5f * dt;
  yaw += drag.x * 0.005f + (window.key_down(Key::Right) ? turn : 0.0f) - (window.key_down(Key::Left) ? turn : 0.0f);
  pitch += -drag.y * 0.005f + (window.key_down(Key::Up) ? turn : 0.0f) - (window.key_down(Key::Down) ? turn : 0.0f);
  pitch = std::clamp(pitch, -1.5f, 1.5f);
  const glm::vec3 fwd = forward();
  const glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 1, 0)));
  const float speed = 0.4f * speed_scale * dt * (window.key_down(Key::LeftShift) ? 4.0f : 1.0f);
  if (window.key_down(Key::W)) eye += fwd * speed;
  if (window.key_down(Key::S)) eye -= fwd * speed;
  if (window.key_down(Key::D)) eye += right * speed;
  if (window.key_down(Key::A)) eye -= right * speed;
  if (window.key_down(Key::E)) eye.y += speed;
  if (window.key_down(Key::Q)) eye.y -= speed;
}

}  // namespace walkthrough
