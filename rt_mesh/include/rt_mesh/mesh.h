// rt_mesh/mesh.h — indexed triangle meshes and OBJ reading/writing.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "rt_mesh/result.h"
#include "rt_mesh/triangulation.h"

namespace rtm {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

/// Positions (#V) and triangles (#F, vertex ids into positions).
struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;
};

/// Reads the vertices and faces of a Wavefront OBJ (polygons are fan
/// triangulated; texture/normal indices ignored; negative indices resolved).
/// Errors name the file and line: "mesh.obj:17: face index 90 out of range".
/// Rejects non-finite coordinates.
Result<Mesh> load_obj(const std::filesystem::path& path);

/// The mesh without vertices that no triangle uses; the others keep their
/// order (first use), triangles are renumbered.
Mesh drop_unused_vertices(const Mesh& mesh);

/// Writes positions and triangles as OBJ (every vertex, in order). Writes to
/// a temporary file in the same folder and renames it into place.
Status save_obj(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace rtm
