// walkthrough/scene.h — the scene file (samples/walkthrough/scene.json): the
// objects, their LOD and morph scripts, the camera path. Errors are thrown as
// Failure with one line naming the file and the element.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace walkthrough {

struct Failure {
  std::string message;
};

[[noreturn]] void fail(const std::string& m);

/// The text with line breaks turned into spaces (one-line errors).
std::string one_line(std::string s);

struct ObjectSpec {
  std::filesystem::path asset;
  glm::vec3 position{0.0f};
  float radius = 1.0f;   // world radius of the asset's bounding sphere
  float yaw_degrees = 0.0f;
  float squash_y = 1.0f;  // vertical scale after placement (a mountain flattened into a ground)
  std::string lod = "screen";    // screen | distance | fixed
  float level = 1.0f;            // for lod = fixed
  std::string morph = "pingpong";  // pingpong | fixed (morph assets only)
  float t = 0.0f;                  // fixed t, or the phase offset of the ping-pong in [0, 1)
  float period = 0.0f;             // ping-pong period in frames; 0 = the whole run
};

struct SceneSpec {
  std::vector<ObjectSpec> objects;
  std::vector<glm::vec3> eye, look;  // camera keyframes (Catmull-Rom); empty = generated
  float fov_degrees = 45.0f;
  float pixel_error = 1.0f;  // screen-space tolerance, pixels
};

/// Reads and checks SCENE.json; relative asset paths are taken from
/// `asset_dir` (empty: the scene's folder).
SceneSpec load_scene(const std::filesystem::path& path, const std::filesystem::path& asset_dir);

}  // namespace walkthrough
