// rt_mesh/asset/obj.h — Wavefront OBJ reading and writing.
#pragma once

#include <array>
#include <filesystem>
#include <vector>

#include "rt_mesh/core/mesh.h"
#include "rt_mesh/core/result.h"

namespace rtm {

/// Reads the vertices and faces of a Wavefront OBJ (polygons are fan
/// triangulated; texture/normal indices ignored, see read_obj; negative indices resolved).
/// Errors name the file and line: "mesh.obj:17: face index 90 out of range".
/// Rejects non-finite coordinates. O(file size).
Result<Mesh> load_obj(const std::filesystem::path& path);

/// An OBJ as read: the mesh (as load_obj gives it), the texture coordinates
/// (vt: u, v; 2 per entry) and, per triangle, the vt index of each corner
/// (-1 where the face gives none).
struct ObjFile {
  Mesh mesh;
  std::vector<float> texcoords;
  std::vector<std::array<long, 3>> triangle_texcoords;
};
/// Same errors as load_obj, plus malformed or out-of-range vt. O(file size).
Result<ObjFile> read_obj(const std::filesystem::path& path);

/// Writes positions and triangles as OBJ (every vertex, in order), through
/// write_file_atomically(). O(V + F).
Status save_obj(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace rtm
