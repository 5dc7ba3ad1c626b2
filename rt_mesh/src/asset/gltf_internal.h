// Internal to the asset part: the glTF reader and writer share tinygltf's
// model and these helpers (src/asset/gltf_*.cpp). Never included from a
// public header, so tinygltf stays inside src/asset/.
//
// Debian's libtinygltf is a shared library holding the implementation, so
// TINYGLTF_IMPLEMENTATION is not defined anywhere in this project.
//
// Untrusted input is checked before tinygltf sees it and again before any
// byte is read:
//  - the GLB container (magic, version, length, chunk lengths) is validated
//    (gltf_parse.cpp), because tinygltf 2.7.0's BIN chunk bound forgets the
//    8-byte chunk header;
//  - the JSON is pre-scanned (nesting depth, since tinygltf converts extras
//    recursively) and pre-parsed with nlohmann: buffer byteLength against
//    LoadLimits, buffer views within their buffers, and every buffer/image
//    URI: data: URIs are fine, relative paths inside the asset's folder are
//    fine, anything else (another scheme, absolute, "..") is refused
//    (gltf_sandbox.cpp);
//  - tinygltf gets file-system callbacks that refuse any file outside the
//    asset's folder (it also searches the working directory otherwise), do no
//    "~" expansion and never write, and an image loader that only keeps the
//    encoded bytes (no image decoding of untrusted data);
//  - every accessor that is read is checked (index, bufferView, buffer,
//    componentType/type, byteOffset + extent within the view) before its bytes
//    are copied with memcpy (gltf_accessors.cpp).
// The extras are read from the nlohmann document, not from tinygltf's Value
// (which truncates integers to int and silently drops nulls and empty arrays).
#pragma once

#include <tiny_gltf.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <initializer_list>
#include <string>
#include <vector>

#include "rt_mesh/asset/gltf.h"

namespace rtm::gltf_io {

namespace fs = std::filesystem;
using json = nlohmann::json;

inline constexpr int kVersion = 1;       ///< extras.rtmesh.version
inline constexpr int kMorphVersion = 1;  ///< extras.rtmesh.morph.version
inline constexpr int kMaxJsonDepth = 128;

inline constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
inline constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
inline constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
inline constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
inline constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
inline constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// ---- names and sizes (gltf_accessors.cpp)
std::string str(std::size_t v);
std::string lower(std::string s);
/// One line: tinygltf's multi-line messages joined with "; ".
std::string one_line(const std::string& s);
const char* component_name(int c);
std::size_t component_size(int c);
const char* type_name(int t);
std::size_t type_components(int t);
const char* mode_name(int m);
inline bool is_gltf_extension(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".gltf" || e == ".glb";
}
inline std::string primitive_where(const std::string& F, std::size_t mi, std::size_t pi) {
  return F + ": meshes[" + str(mi) + "].primitives[" + str(pi) + "]";
}

// ---- files and URIs (gltf_sandbox.cpp)
bool is_data_uri(const std::string& uri);
std::string percent_decode(const std::string& s);
/// Why a buffer/image URI is refused, or nullopt when it may be read.
std::optional<std::string> uri_problem(const std::string& uri);
/// True iff `p` (after resolving symlinks) lies inside the folder `base`.
bool inside(const fs::path& base, const fs::path& p);
struct FsContext {
  fs::path base;  ///< canonical asset folder
  std::uint64_t max_bytes = 0;
};
/// tinygltf's file-system callbacks (user data: a FsContext).
bool fs_exists(const std::string& p, void* user);
std::string fs_expand(const std::string& p, void*);
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& p, void* user);
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*);
std::string sniff_mime(const unsigned char* b, std::size_t n);

// ---- scene graph (gltf_scene.cpp)
/// The node hierarchy of the whole document, as glTF 2.0 (3.5.2) requires:
/// every index in nodes[*].children and scenes[*].nodes names a node, no
/// cycle, no node with two parents, a scene lists only parentless nodes and
/// each once (a node may be a root of several scenes). Errors name the
/// reference or the node: "F: nodes[3]: reached twice (a cycle or two
/// parents)". Run by parse_gltf, so on every glTF read (load_source for the
/// bake, load_asset); read_scene_graph relies on it. O(nodes + references).
Status check_node_graph(const std::string& F, const json& root);
/// Materials, images (encoded bytes) and the default scene's mesh instances.
/// Errors name the node or image. O(nodes + images + materials).
Result<SceneGraph> read_scene_graph(const tinygltf::Model& m, const std::string& file);
/// tinygltf's image loader: keeps the encoded bytes, decodes nothing.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*);
/// tinygltf's image writer: images outside buffer views as data: URIs.
bool embed_image(const std::string*, const std::string*, const tinygltf::Image* image, bool, std::string* out_uri,
                 void*);

// ---- parsing (gltf_parse.cpp)
struct Parsed {
  std::shared_ptr<tinygltf::Model> model;
  json root;
  std::vector<std::string> notes;
};
/// Container and JSON pre-checks, tinygltf, post-checks.
Result<Parsed> parse_gltf(const fs::path& path, const LoadLimits& limits);

// ---- accessors (gltf_accessors.cpp)
/// A checked view of an accessor's elements.
struct ElementView {
  const unsigned char* base = nullptr;
  std::size_t stride = 0, count = 0;
  int component = 0;
  std::size_t components = 0;
};
/// Checks accessor `index` and returns its bytes. `what` names the user
/// ("truck.glb: meshes[0].primitives[1]: indices"); errors read
/// "<what> accessors[7]: <reason>".
Result<ElementView> accessor_view(const tinygltf::Model& m, long long index, const std::string& what);
Status expect_format(const tinygltf::Model& m, long long index, const std::string& what, int component, int type);
template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
/// Reads a FLOAT accessor of the given type; every value must be finite.
Result<std::vector<float>> read_floats(const tinygltf::Model& m, long long index, const std::string& what, int type);
/// Reads an UNSIGNED_INT SCALAR accessor.
Result<std::vector<std::uint32_t>> read_u32(const tinygltf::Model& m, long long index, const std::string& what);
/// Reads a vertex attribute as floats, `out_components` per element (an
/// element with fewer components is padded with 1, as COLOR_0 VEC3 -> alpha
/// 1): FLOAT, or normalized UNSIGNED_BYTE / UNSIGNED_SHORT (the glTF rules
/// for TEXCOORD_n and COLOR_n). `types` lists the accepted accessor types;
/// the count must be `count`; every value finite.
Result<std::vector<float>> read_attribute(const tinygltf::Model& m, long long index, const std::string& what,
                                          std::size_t count, std::initializer_list<int> types,
                                          std::size_t out_components, bool allow_normalized);
/// Reads an index accessor (UNSIGNED_BYTE/SHORT/INT SCALAR).
Result<std::vector<std::uint32_t>> read_indices(const tinygltf::Model& m, long long index, const std::string& what);

/// Appends typed arrays to one buffer, one buffer view and one accessor each.
class BulkWriter {
 public:
  BulkWriter(tinygltf::Model& m, int buffer) : m_(m), buffer_(buffer) {}
  int add(const void* data, std::size_t bytes, std::size_t count, int component, int type, int target = 0);
  int u32(const std::vector<std::uint32_t>& v, int target = 0) {
    return add(v.data(), v.size() * 4, v.size(), kUInt, TINYGLTF_TYPE_SCALAR, target);
  }
  int f32(const std::vector<float>& v, int type, int target = 0) {
    const std::size_t n = type_components(type);
    return add(v.data(), v.size() * 4, v.size() / n, kFloat, type, target);
  }
  void pad();

 private:
  tinygltf::Model& m_;
  int buffer_;
};

/// One extras object (extras.rtmesh or extras.rtmesh.morph): its typed keys
/// and the accessors it names, each checked; every error starts with `where`
/// and names the key ("...: extras.rtmesh.chart_uv: accessor 9 out of range").
class ExtrasReader {
 public:
  ExtrasReader(const tinygltf::Model& m, const json& object, std::string where)
      : m_(m), r_(object), where_(std::move(where)) {}
  const std::string& where() const { return where_; }
  /// "version" is the integer `expected`.
  Status version(int expected) const;
  /// An integer in [lo, hi].
  Result<std::int64_t> integer(const char* key, std::int64_t lo, std::int64_t hi) const;
  /// A finite number.
  Result<double> number(const char* key) const;
  /// An UNSIGNED_INT SCALAR accessor; absent and not required: empty.
  Result<std::vector<std::uint32_t>> u32s(const char* key, bool required) const;
  /// A FLOAT accessor of `type`; absent and not required: empty.
  Result<std::vector<float>> f32s(const char* key, bool required, int type) const;
  /// Prefix sums of a per-chart array: `charts` + 1 entries, the first 0,
  /// never decreasing, the last equal to the size of `data_key`.
  Result<std::vector<std::uint32_t>> offsets(const char* key, std::size_t charts, std::size_t data_count,
                                             const char* data_key) const;

 private:
  /// Absent: nullopt (or an error when required); present: a valid index.
  Result<std::optional<long long>> accessor(const char* key, bool required) const;
  const tinygltf::Model& m_;
  const json& r_;
  std::string where_;
};

/// The elements [begin, end) of a per-chart array of `stride` values per element.
template <class T>
std::vector<T> slice(const std::vector<T>& all, std::size_t begin, std::size_t end, std::size_t stride = 1) {
  return std::vector<T>(all.begin() + std::ptrdiff_t(stride * begin), all.begin() + std::ptrdiff_t(stride * end));
}

/// Per-chart arrays concatenated for writing, and their prefix sums.
template <class Chart, class T>
std::vector<T> concat(const std::vector<Chart>& charts, std::vector<T> Chart::*member) {
  std::vector<T> out;
  for (const Chart& c : charts) out.insert(out.end(), (c.*member).begin(), (c.*member).end());
  return out;
}
template <class Chart, class T>
std::vector<std::uint32_t> prefix_offsets(const std::vector<Chart>& charts, std::vector<T> Chart::*member) {
  std::vector<std::uint32_t> out{0};
  for (const Chart& c : charts) out.push_back(out.back() + std::uint32_t((c.*member).size()));
  return out;
}

// ---- reading (gltf_read.cpp, gltf_morph.cpp)
/// Every triangle primitive of every mesh, checked and read.
Result<SourceScene> extract_primitives(const fs::path& path, Parsed& parsed);
/// One primitive's extras.rtmesh from the JSON document.
Result<BakedMesh> read_rtmesh(const tinygltf::Model& m, const json& prim_json, const SourcePrimitive& sp,
                              const std::string& where);
/// extras.rtmesh.morph and morph target 0 of the primitive.
Result<std::shared_ptr<const MorphMesh>> read_morph(const tinygltf::Model& m, const json& r, const SourcePrimitive& sp,
                                                    const tinygltf::Primitive& prim, const std::string& X);

// ---- writing (gltf_write.cpp, gltf_morph.cpp)
/// extras.rtmesh.morph, and morph target 0 (t = 1 positions and normals as
/// displacements) on the primitive.
tinygltf::Value morph_extras(BulkWriter& w, const MorphMesh& mm, tinygltf::Model& m, tinygltf::Primitive& prim,
                             std::size_t mesh_index);
/// Three floats per vector.
std::vector<float> flat3(const std::vector<Vec3>& v);

}  // namespace rtm::gltf_io
