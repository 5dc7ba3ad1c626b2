// rt_mesh/asset/obj.h — Wavefront OBJ reading and writing.
#pragma once

#include <filesystem>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// Reads the vertices and faces of a Wavefront OBJ (polygons are fan
/// triangulated; texture/normal indices ignored; negative indices resolved).
/// Errors name the file and line: "mesh.obj:17: face index 90 out of range".
/// Rejects non-finite coordinates. O(file size).
Result<Mesh> load_obj(const std::filesystem::path& path);

/// Writes positions and triangles as OBJ (every vertex, in order), through
/// write_file_atomically(). O(V + F).
Status save_obj(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace rtm
