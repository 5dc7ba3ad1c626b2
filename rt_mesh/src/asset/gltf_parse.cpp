// Parsing .gltf/.glb: the GLB container and JSON pre-checks, tinygltf with the
// sandbox callbacks, and post-checks that line the model up with the JSON.
#include "gltf_internal.h"

#include "rt_mesh/asset/file_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace rtm::gltf_io {

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

/// Deepest [ / { nesting outside strings.
int json_depth(const char* s, std::size_t n) {
  int depth = 0, max_depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

/// The decoded size of a base64 data: URI, nullopt for other URIs.
std::optional<std::uint64_t> data_uri_bytes(const std::string& uri) {
  if (!is_data_uri(uri)) return std::nullopt;
  const std::size_t comma = uri.find(',');
  if (comma == std::string::npos || comma < 7 || uri.compare(comma - 7, 7, ";base64") != 0) return std::nullopt;
  std::uint64_t chars = 0;
  for (std::size_t i = comma + 1; i < uri.size(); ++i) {
    const char c = uri[i];
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/') ++chars;
  }
  return chars * 6 / 8;
}

bool get_index(const json& o, const char* key, std::uint64_t& v) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_number_integer() || (it->is_number_integer() && !it->is_number_unsigned() &&
                                                     it->get<std::int64_t>() < 0))
    return false;
  v = it->get<std::uint64_t>();
  return true;
}

/// Runs check(i, element, base) on every element of the top-level array
/// root[key] (absent: none) after checking that it is an array of objects;
/// `base` names the element ("F: key[i]"). `count` receives the array's size.
template <class Check>
Status each_object(const std::string& F, const json& root, const char* key, std::size_t& count, Check&& check) {
  count = 0;
  const auto it = root.find(key);
  if (it == root.end()) return {};
  if (!it->is_array()) return make_error(F + ": " + key + " is not an array");
  count = it->size();
  for (std::size_t i = 0; i < it->size(); ++i) {
    const json& o = (*it)[i];
    const std::string base = F + ": " + key + "[" + str(i) + "]";
    if (!o.is_object()) return make_error(base + ": not an object");
    if (Status s = check(i, o, base); !s) return s;
  }
  return {};
}

/// A buffer: byteLength within the limit, its URI allowed, its bytes there
/// (data URI, a file in the asset's folder, or the GLB binary chunk).
Status check_buffer(std::size_t i, const json& b, const std::string& where, bool binary, std::uint64_t bin_size,
                    const LoadLimits& limits, const fs::path& base, std::uint64_t& length) {
  if (!get_index(b, "byteLength", length)) return make_error(where + "byteLength missing or not a non-negative integer");
  if (length > limits.max_buffer_bytes)
    return make_error(where + "byteLength " + str(length) + " exceeds the limit " + str(limits.max_buffer_bytes));
  const auto uri = b.find("uri");
  if (uri == b.end()) {
    if (!binary) return make_error(where + "no uri");
    if (i != 0) return make_error(where + "no uri (only buffers[0] may be the GLB binary chunk)");
    if (length > bin_size)
      return make_error(where + "byteLength " + str(length) + " exceeds the GLB binary chunk (" + str(bin_size) +
                        " bytes)");
    return {};
  }
  if (!uri->is_string()) return make_error(where + "uri is not a string");
  const std::string u = uri->get<std::string>();
  if (auto why = uri_problem(u)) return make_error(where + "uri \"" + u.substr(0, 80) + "\" " + *why);
  if (auto held = data_uri_bytes(u); held && *held != length)
    return make_error(where + "data URI holds " + str(*held) + " bytes, byteLength " + str(length));
  if (is_data_uri(u)) return {};
  // An external file in the asset's folder, exactly byteLength bytes (what
  // tinygltf requires; checked here to name the buffer).
  const fs::path file = base / percent_decode(u);
  std::error_code ec;
  if (!inside(base, file) || !fs::is_regular_file(file, ec))
    return make_error(where + "uri \"" + u.substr(0, 80) + "\": no such file in the asset's folder");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) return make_error(where + "uri \"" + u.substr(0, 80) + "\": cannot read (" + ec.message() + ")");
  if (size != length)
    return make_error(where + "byteLength " + str(length) + ", but the file \"" + u.substr(0, 80) + "\" has " +
                      str(size) + " bytes");
  return {};
}

Status precheck_json(const std::string& F, const json& root, bool binary, std::uint64_t bin_size,
                     const LoadLimits& limits, const fs::path& base, std::vector<std::uint64_t>& buffer_lengths) {
  if (!root.is_object()) return make_error(F + ": the JSON root is not an object");
  if (const auto it = root.find("extensionsRequired"); it != root.end() && it->is_array()) {
    for (const json& e : *it) {
      if (!e.is_string()) continue;
      const std::string name = e.get<std::string>();
      if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
          name == "KHR_meshopt_compression")
        return make_error(F + ": extensionsRequired: " + name + " is not supported");
    }
  }
  auto check_buffers = [&](std::size_t i, const json& o, const std::string& e) -> Status {
    std::uint64_t length = 0;
    if (Status st = check_buffer(i, o, e + ": ", binary, bin_size, limits, base, length); !st) return st;
    buffer_lengths.push_back(length);
    return {};
  };
  std::size_t n_buffers = 0;
  if (Status s = each_object(F, root, "buffers", n_buffers, check_buffers); !s) return s;
  auto check_buffer_views = [&](std::size_t, const json& v, const std::string& e) -> Status {
    const std::string where = e + ": ";
    std::uint64_t buffer = 0, offset = 0, length = 0;
    if (!get_index(v, "buffer", buffer) || buffer >= buffer_lengths.size())
      return make_error(where + "buffer missing or out of range (" + str(buffer_lengths.size()) + " buffers)");
    if (v.contains("byteOffset") && !get_index(v, "byteOffset", offset))
      return make_error(where + "byteOffset is not a non-negative integer");
    if (!get_index(v, "byteLength", length) || length == 0)
      return make_error(where + "byteLength missing or not a positive integer");
    if (offset > buffer_lengths[buffer] || length > buffer_lengths[buffer] - offset)
      return make_error(where + "byteOffset " + str(offset) + " + byteLength " + str(length) + " exceeds buffers[" +
                        str(buffer) + "] (" + str(buffer_lengths[buffer]) + " bytes)");
    if (v.contains("byteStride")) {
      std::uint64_t stride = 0;
      if (!get_index(v, "byteStride", stride) || stride < 4 || stride > 252 || stride % 4 != 0)
        return make_error(where + "byteStride must be a multiple of 4 in [4, 252]");
    }
    return {};
  };
  std::size_t n_views = 0;
  if (Status s = each_object(F, root, "bufferViews", n_views, check_buffer_views); !s) return s;
  auto check_images = [&](std::size_t, const json& im, const std::string& e) -> Status {
    const std::string where = e + ": ";
    if (const auto uri = im.find("uri"); uri != im.end()) {
      if (!uri->is_string()) return make_error(where + "uri is not a string");
      const std::string u = uri->get<std::string>();
      if (auto why = uri_problem(u)) return make_error(where + "uri \"" + u.substr(0, 80) + "\" " + *why);
    }
    if (im.contains("bufferView")) {
      std::uint64_t view = 0;
      if (!get_index(im, "bufferView", view) || view >= n_views)
        return make_error(where + "bufferView missing or out of range");
    }
    return {};
  };
  std::size_t n_images = 0;
  if (Status s = each_object(F, root, "images", n_images, check_images); !s) return s;
  // Accessors and the references to them (tinygltf's own messages name
  // neither the element nor the index).
  auto check_accessors = [&](std::size_t, const json& a, const std::string& e) -> Status {
    const std::string where = e + ": ";
    std::uint64_t v = 0;
    if (a.contains("bufferView") && (!get_index(a, "bufferView", v) || v >= n_views))
      return make_error(where + "bufferView " + a["bufferView"].dump() + " out of range (" + str(n_views) +
                        " buffer views)");
    if (a.contains("byteOffset") && !get_index(a, "byteOffset", v))
      return make_error(where + "byteOffset is not a non-negative integer");
    if (!get_index(a, "componentType", v) || component_size(int(std::min<std::uint64_t>(v, 1u << 30))) == 0)
      return make_error(where + "componentType missing or invalid");
    if (!get_index(a, "count", v) || v == 0) return make_error(where + "count missing or not a positive integer");
    const auto type = a.find("type");
    static const char* kTypes[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
    if (type == a.end() || !type->is_string() ||
        std::none_of(std::begin(kTypes), std::end(kTypes), [&](const char* t) { return *type == t; }))
      return make_error(where + "type missing or invalid");
    return {};
  };
  std::size_t n_accessors = 0;
  if (Status s = each_object(F, root, "accessors", n_accessors, check_accessors); !s) return s;
  auto ref = [&](const json& o, const std::string& where) -> Status {
    if (!o.is_number_integer() || (!o.is_number_unsigned() && o.get<std::int64_t>() < 0))
      return make_error(where + ": accessor " + o.dump().substr(0, 40) + " is not a valid index");
    const std::uint64_t v = o.get<std::uint64_t>();
    if (v >= n_accessors)
      return make_error(where + ": accessor " + str(v) + " out of range (" + str(n_accessors) + " accessors)");
    return {};
  };
  auto check_meshes = [&](std::size_t, const json& mj, const std::string& mw) -> Status {
    const auto prims = mj.find("primitives");
    if (prims == mj.end() || !prims->is_array()) return make_error(mw + ".primitives: missing or not an array");
    for (std::size_t pi = 0; pi < prims->size(); ++pi) {
      const json& pj = (*prims)[pi];
      const std::string pw = mw + ".primitives[" + str(pi) + "]";
      if (!pj.is_object()) return make_error(pw + ": not an object");
      if (const auto idx = pj.find("indices"); idx != pj.end())
        if (auto s = ref(*idx, pw + ".indices"); !s) return s;
      const auto attrs = pj.find("attributes");
      if (attrs == pj.end() || !attrs->is_object()) return make_error(pw + ".attributes: missing or not an object");
      for (const auto& [name, acc] : attrs->items())
        if (auto s = ref(acc, pw + ".attributes." + name.substr(0, 40)); !s) return s;
      if (const auto targets = pj.find("targets"); targets != pj.end()) {
        if (!targets->is_array()) return make_error(pw + ".targets: not an array");
        for (std::size_t t = 0; t < targets->size(); ++t) {
          const json& tj = (*targets)[t];
          if (!tj.is_object()) return make_error(pw + ".targets[" + str(t) + "]: not an object");
          for (const auto& [name, acc] : tj.items())
            if (auto s = ref(acc, pw + ".targets[" + str(t) + "]." + name.substr(0, 40)); !s) return s;
        }
      }
    }
    return {};
  };
  std::size_t n_meshes = 0;
  if (Status s = each_object(F, root, "meshes", n_meshes, check_meshes); !s) return s;
  return {};
}

Result<Parsed> parse_gltf(const fs::path& path, const LoadLimits& limits) {
  const std::string F = path.string();
  auto bytes = read_file(path, std::numeric_limits<std::uint32_t>::max() - 1);
  if (!bytes) return bytes.error();
  const std::vector<unsigned char>& data = bytes.value();
  if (data.empty()) return make_error(F + ": empty file");

  const bool binary = data.size() >= 4 && std::memcmp(data.data(), "glTF", 4) == 0;
  const char* json_text = reinterpret_cast<const char*>(data.data());
  std::size_t json_size = data.size();
  std::uint64_t bin_size = 0;
  if (binary) {
    // GLB: 12-byte header, JSON chunk, optional BIN chunk (the spec's layout).
    if (data.size() < 20) return make_error(F + ": truncated GLB (" + str(data.size()) + " bytes)");
    const std::uint32_t version = le32(&data[4]), length = le32(&data[8]);
    if (version != 2) return make_error(F + ": GLB version " + str(version) + " unsupported (this reader knows 2)");
    if (length != data.size())
      return make_error(F + ": GLB header says " + str(length) + " bytes, the file has " + str(data.size()) +
                        (length > data.size() ? " (truncated)" : ""));
    const std::uint64_t json_len = le32(&data[12]);
    if (le32(&data[16]) != 0x4E4F534Au) return make_error(F + ": GLB first chunk is not JSON");
    if (json_len == 0 || 20 + json_len > length)
      return make_error(F + ": GLB JSON chunk length " + str(json_len) + " exceeds the file (truncated?)");
    json_text = reinterpret_cast<const char*>(&data[20]);
    json_size = json_len;
    const std::uint64_t bin_at = 20 + json_len;
    if (bin_at < length) {
      if (bin_at % 4 != 0) return make_error(F + ": GLB JSON chunk length " + str(json_len) + " is not 4-aligned");
      if (bin_at + 8 > length) return make_error(F + ": GLB truncated chunk header at byte " + str(bin_at));
      const std::uint64_t bin_len = le32(&data[bin_at]);
      if (le32(&data[bin_at + 4]) != 0x004E4942u)
        return make_error(F + ": GLB second chunk is not BIN");
      if (bin_at + 8 + bin_len > length)
        return make_error(F + ": GLB BIN chunk length " + str(bin_len) + " exceeds the file (truncated?)");
      bin_size = bin_len;
    }
  }
  if (json_depth(json_text, json_size) > kMaxJsonDepth)
    return make_error(F + ": JSON nested deeper than " + str(kMaxJsonDepth) + " levels");

  Parsed out;
  try {
    out.root = json::parse(json_text, json_text + json_size);
  } catch (const json::parse_error& e) {
    return make_error(F + ": invalid JSON at byte " + str(e.byte) + (binary ? " of the GLB JSON chunk" : ""));
  } catch (const json::exception& e) {  // e.g. out_of_range: a number too large for a double
    const std::string what = e.what();
    const std::size_t close = what.find("] ");
    return make_error(F + ": invalid JSON: " + one_line(close == std::string::npos ? what : what.substr(close + 2)));
  }

  std::error_code ec;
  FsContext ctx;
  ctx.base = fs::weakly_canonical(fs::absolute(path, ec).parent_path(), ec);
  ctx.max_bytes = limits.max_buffer_bytes;
  if (ec) return make_error(F + ": cannot resolve the asset's folder (" + ec.message() + ")");
  std::vector<std::uint64_t> buffer_lengths;
  if (auto s = precheck_json(F, out.root, binary, bin_size, limits, ctx.base, buffer_lengths); !s) return s.error();
  if (auto s = check_node_graph(F, out.root); !s) return s.error();

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &ctx});
  loader.SetImageLoader(&keep_image_bytes, nullptr);
  out.model = std::make_shared<tinygltf::Model>();
  std::string err, warn;
  bool ok = false;
  try {
    if (binary)
      ok = loader.LoadBinaryFromMemory(out.model.get(), &err, &warn, data.data(), static_cast<unsigned>(data.size()),
                                       ctx.base.string());
    else
      ok = loader.LoadASCIIFromString(out.model.get(), &err, &warn, json_text, static_cast<unsigned>(json_size),
                                      ctx.base.string());
  } catch (const std::exception& e) {
    return make_error(F + ": " + one_line(e.what()));
  }
  if (!ok) return make_error(F + ": " + (err.empty() ? std::string("invalid glTF") : one_line(err)));
  if (!warn.empty()) out.notes.push_back(one_line(warn));

  const tinygltf::Model& m = *out.model;
  if (m.buffers.size() != buffer_lengths.size())
    return make_error(F + ": buffers: " + str(m.buffers.size()) + " read, " + str(buffer_lengths.size()) + " declared");
  for (std::size_t i = 0; i < m.buffers.size(); ++i)
    if (m.buffers[i].data.size() != buffer_lengths[i])
      return make_error(F + ": buffers[" + str(i) + "]: " + str(m.buffers[i].data.size()) + " bytes read, byteLength " +
                        str(buffer_lengths[i]));
  // tinygltf silently drops primitives it cannot parse: the JSON and the model
  // must line up, since extras are read from the JSON by index.
  const auto meshes = out.root.find("meshes");
  const std::size_t json_meshes = meshes != out.root.end() && meshes->is_array() ? meshes->size() : 0;
  if (json_meshes != m.meshes.size())
    return make_error(F + ": meshes: " + str(m.meshes.size()) + " parsed of " + str(json_meshes));
  for (std::size_t i = 0; i < json_meshes; ++i) {
    const json& mj = (*meshes)[i];
    const auto prims = mj.is_object() ? mj.find("primitives") : mj.end();
    const std::size_t n = mj.is_object() && prims != mj.end() && prims->is_array() ? prims->size() : 0;
    if (n != m.meshes[i].primitives.size())
      return make_error(F + ": meshes[" + str(i) + "].primitives: " + str(m.meshes[i].primitives.size()) +
                        " parsed of " + str(n) + " (an invalid primitive)");
  }
  // The node hierarchy (read_scene_graph walks the model's nodes and scenes,
  // which line up with the JSON's).
  const auto count = [&](const char* key) {
    const auto it = out.root.find(key);
    return it != out.root.end() && it->is_array() ? it->size() : 0;
  };
  if (count("nodes") != m.nodes.size() || count("scenes") != m.scenes.size())
    return make_error(F + ": nodes/scenes: " + str(m.nodes.size()) + "/" + str(m.scenes.size()) + " parsed of " +
                      str(count("nodes")) + "/" + str(count("scenes")));
  for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = m.bufferViews[i];
    if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size() ||
        v.byteOffset > m.buffers[std::size_t(v.buffer)].data.size() ||
        v.byteLength > m.buffers[std::size_t(v.buffer)].data.size() - v.byteOffset)
      return make_error(F + ": bufferViews[" + str(i) + "]: outside its buffer");
  }
  return out;
}

}  // namespace rtm::gltf_io
