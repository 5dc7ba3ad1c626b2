// rt_mesh/asset/scene.h — what the I/O reads and writes: the input's
// triangle primitives (attribute vertices as stored, plus the weld to
// topological vertices) and a loaded asset (each primitive with its baked
// charts and, for a morph asset, its morph).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rt_mesh/asset/baked.h"
#include "rt_mesh/asset/morph.h"
#include "rt_mesh/core/mesh.h"

namespace rtm {

/// One triangle primitive of the input, in its own attribute-vertex ids.
struct SourcePrimitive {
  std::string name;  ///< "mesh 0 (Truck) primitive 1", or the OBJ file name
  Mesh mesh;         ///< positions and triangles as in the file (attribute vertices)
  /// Per attribute vertex: its topological representative — the smallest
  /// attribute vertex id with exactly the same position (glTF splits
  /// vertices at uv seams; topology welds them).
  std::vector<std::uint32_t> weld;
  /// Per attribute vertex, as stored (empty when the input has none):
  /// TEXCOORD_0 (2 floats), NORMAL (3), COLOR_0 as RGBA (4; VEC3 gets alpha 1).
  std::vector<float> texcoords, normals, colors;
  int material = -1;                        ///< glTF material index, -1 = default
  /// Per attribute vertex: the input's vertex it copies (set by a glTF
  /// --repair that split vertices; empty = the vertices are the input's). The
  /// writer rebuilds every attribute and morph target of the primitive
  /// through it, and writes new indices.
  std::vector<std::uint32_t> source_vertex;
  int gltf_mesh = -1, gltf_primitive = -1;  ///< -1 for OBJ input
};

struct SourceScene {
  std::filesystem::path path;
  std::vector<SourcePrimitive> primitives;
  std::vector<std::string> notes;  ///< e.g. "mesh 2 primitive 0: mode LINES skipped"
  std::shared_ptr<void> document;  ///< the parsed glTF document (opaque), null for OBJ
};

struct AssetPrimitive {
  SourcePrimitive source;  ///< positions and full-detail indices as stored
  BakedMesh baked;         ///< charts, corners (in attribute vertex ids)
  /// Morph assets (`rtmesh morph-bake`): the morph over the primitive's
  /// vertices (the union of source and destination vertices); `baked` is its
  /// t = 0 end. Null for an ordinary asset.
  std::shared_ptr<const MorphMesh> morph;
};

/// A base-color texture reference of a material (glTF textureInfo and its
/// sampler; filters and wraps are the glTF enums, -1 = not given).
struct TextureInfo {
  int image = -1;  ///< index into SceneGraph::images, -1 = none
  int texcoord = 0;
  int mag_filter = -1, min_filter = -1;
  int wrap_s = 10497, wrap_t = 10497;  ///< REPEAT
};

struct MaterialInfo {
  std::string name;
  float base_color_factor[4] = {1, 1, 1, 1};
  TextureInfo base_color;
  bool double_sided = false;
};

/// An image as stored: its encoded bytes (PNG, JPEG, KTX2, ...) from a
/// buffer view, a data URI or a file in the asset's folder; decoding is the
/// renderer's.
struct ImageInfo {
  std::string name, uri, mime_type;
  std::vector<std::uint8_t> bytes;
};

/// One mesh placed by a node of the scene: the node's world matrix (column
/// major, the product of its ancestors' matrices or TRS).
struct MeshInstance {
  int node = -1;
  int mesh = -1;  ///< glTF mesh index (SourcePrimitive::gltf_mesh)
  std::string name;
  float world[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

/// What a viewer needs besides the primitives: materials, images, and the
/// meshes as the default scene's node hierarchy places them.
struct SceneGraph {
  std::vector<MaterialInfo> materials;
  std::vector<ImageInfo> images;
  std::vector<MeshInstance> instances;
};

struct Asset {
  std::filesystem::path path;
  std::vector<AssetPrimitive> primitives;
  SceneGraph graph;
};

/// Per position: the smallest index with bit-identical coordinates (+0 and
/// -0 are the same). O(V) expected (hashing).
std::vector<std::uint32_t> compute_weld(std::span<const Vec3> positions);

/// Per attribute vertex: the smallest attribute vertex with the same
/// position and the same texcoords, normal and colour (bit-identical). Two
/// vertices with the same weld() but different attribute_weld() are the two
/// sides of a seam. O(V) expected (hashing).
std::vector<std::uint32_t> attribute_weld(const SourcePrimitive& primitive);

/// The primitive's mesh with every triangle in welded ids: the input of the
/// bake (topological vertices only; the others are left unreferenced). O(F).
Mesh welded_mesh(const SourcePrimitive& primitive);

/// The identity weld: every vertex its own representative (meshes whose
/// vertices are distinct on purpose: repaired splits, morph unions). O(V).
void weld_identity(SourcePrimitive& primitive);

}  // namespace rtm
