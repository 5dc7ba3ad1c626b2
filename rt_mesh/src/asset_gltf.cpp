// Mesh input (.obj/.gltf/.glb) and the baked asset (glTF 2.0 with
// primitive.extras.rtmesh), DESIGN.md "Asset format".
//
// This is the only translation unit that includes tiny_gltf.h. It uses
// Debian's libtinygltf (the TinyGLTF::TinyGLTF shared library, which holds the
// implementation), so TINYGLTF_IMPLEMENTATION is not defined here.
//
// Untrusted input is checked before tinygltf sees it and again before any
// byte is read:
//  - the GLB container (magic, version, length, chunk lengths) is validated
//    here, because tinygltf 2.7.0's BIN chunk bound forgets the 8-byte chunk
//    header;
//  - the JSON is pre-scanned (nesting depth, since tinygltf converts extras
//    recursively) and pre-parsed with nlohmann: buffer byteLength against
//    LoadLimits, buffer views within their buffers, and every buffer/image
//    URI: data: URIs are fine, relative paths inside the asset's folder are
//    fine, anything else (another scheme, absolute, "..") is refused;
//  - tinygltf gets file-system callbacks that refuse any file outside the
//    asset's folder (it also searches the working directory otherwise), do no
//    "~" expansion and never write, and an image loader that only keeps the
//    encoded bytes (no image decoding of untrusted data);
//  - every accessor that is read is checked (index, bufferView, buffer,
//    componentType/type, byteOffset + extent within the view) before its bytes
//    are copied with memcpy.
// The extras are read from the nlohmann document, not from tinygltf's Value
// (which truncates integers to int and silently drops nulls and empty arrays).
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rt_mesh/asset.h"
#include "rt_mesh/lod.h"

namespace rtm {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kVersion = 1;
constexpr int kMaxJsonDepth = 128;

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

std::string str(std::size_t v) { return std::to_string(v); }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// One line: tinygltf's multi-line messages joined with "; ".
std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  if (out.size() > 300) out = out.substr(0, 300) + "...";  // tinygltf may quote whole data URIs
  return out;
}

const char* component_name(int c) {
  switch (c) {
    case kByte: return "BYTE";
    case kUByte: return "UNSIGNED_BYTE";
    case kShort: return "SHORT";
    case kUShort: return "UNSIGNED_SHORT";
    case kUInt: return "UNSIGNED_INT";
    case kFloat: return "FLOAT";
    default: return "invalid";
  }
}

std::size_t component_size(int c) {
  switch (c) {
    case kByte:
    case kUByte: return 1;
    case kShort:
    case kUShort: return 2;
    case kUInt:
    case kFloat: return 4;
    default: return 0;
  }
}

const char* type_name(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "invalid";
  }
}

std::size_t type_components(int t) {
  switch (t) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

const char* mode_name(int m) {
  switch (m) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return nullptr;
  }
}

// ---------------------------------------------------------------------------
// Files and URIs

Result<std::vector<unsigned char>> read_whole(const fs::path& path, std::uint64_t max_bytes) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return make_error(path.string() + ": cannot open (" +
                      (ec ? ec.message() : std::string(fs::exists(path) ? "not a regular file" : "no such file")) + ")");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return make_error(path.string() + ": cannot read (" + ec.message() + ")");
  if (size > max_bytes)
    return make_error(path.string() + ": file size " + str(size) + " exceeds the limit " + str(max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string() + ": cannot open (" + std::generic_category().message(errno) + ")");
  std::vector<unsigned char> data(static_cast<std::size_t>(size));
  if (size > 0) in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (!in || static_cast<std::uintmax_t>(in.gcount()) != size) return make_error(path.string() + ": read error");
  return data;
}

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

/// RFC 3986 scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":".
bool has_scheme(const std::string& uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (char c : uri) {
    if (c == ':') return true;
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.') return false;
  }
  return false;
}

std::string percent_decode(const std::string& s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
      out += static_cast<char>(hex(s[i + 1]) * 16 + hex(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

/// Why a buffer/image URI is refused, or nullopt when it may be read.
std::optional<std::string> uri_problem(const std::string& uri) {
  if (is_data_uri(uri)) return std::nullopt;
  if (has_scheme(uri)) return std::string("refused: only data: URIs and relative paths are read");
  const std::string d = percent_decode(uri);
  if (d.find('\0') != std::string::npos) return std::string("refused: contains a NUL byte");
  if (d.empty()) return std::string("refused: empty");
  if (d[0] == '/' || d[0] == '\\' || (d.size() > 1 && d[1] == ':'))
    return std::string("refused: absolute path");
  std::size_t start = 0;
  while (start <= d.size()) {
    std::size_t end = d.find_first_of("/\\", start);
    if (end == std::string::npos) end = d.size();
    if (d.compare(start, end - start, "..") == 0) return std::string("refused: escapes the asset's folder");
    start = end + 1;
  }
  return std::nullopt;
}

/// True iff `p` (after resolving symlinks) lies inside the folder `base`.
bool inside(const fs::path& base, const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  if (ec) return false;
  auto [b_end, c_it] = std::mismatch(base.begin(), base.end(), c.begin(), c.end());
  return b_end == base.end() && c_it != c.end();
}

struct FsContext {
  fs::path base;  ///< canonical asset folder
  std::uint64_t max_bytes = 0;
};

bool fs_exists(const std::string& p, void* user) {
  const auto* ctx = static_cast<const FsContext*>(user);
  std::error_code ec;
  return inside(ctx->base, p) && fs::is_regular_file(p, ec);
}

std::string fs_expand(const std::string& p, void*) { return p; }  // no "~", no environment

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& p, void* user) {
  const auto* ctx = static_cast<const FsContext*>(user);
  if (!inside(ctx->base, p)) {
    if (err) *err += "refused: outside the asset's folder";
    return false;
  }
  auto data = read_whole(p, ctx->max_bytes);
  if (!data) {
    if (err) *err += data.error().message;
    return false;
  }
  *out = std::move(data.value());
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled";
  return false;
}

std::string sniff_mime(const unsigned char* b, std::size_t n) {
  if (n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  if (n >= 12 && std::memcmp(b, "RIFF", 4) == 0 && std::memcmp(b + 8, "WEBP", 4) == 0) return "image/webp";
  if (n >= 12 && std::memcmp(b, "\xABKTX 20\xBB\r\n\x1a\n", 12) == 0) return "image/ktx2";
  return "application/octet-stream";
}

/// Keeps the encoded image bytes (we never decode images). Images stored in a
/// buffer view stay there and are not copied.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->as_is = true;
  if (image->bufferView >= 0) return true;
  if (size > 0) image->image.assign(bytes, bytes + size);
  if (image->mimeType.empty() || image->mimeType == "application/octet-stream")
    image->mimeType = sniff_mime(image->image.data(), image->image.size());
  return true;
}

std::string base64(const unsigned char* p, std::size_t n) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned(p[i]) << 16) | (unsigned(p[i + 1]) << 8) | unsigned(p[i + 2]);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < n) {
    unsigned v = unsigned(p[i]) << 16;
    if (i + 1 < n) v |= unsigned(p[i + 1]) << 8;
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += i + 1 < n ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// Writes images that are not in a buffer view as data: URIs of their
/// original encoded bytes, so the written asset is self-contained.
bool embed_image(const std::string*, const std::string*, const tinygltf::Image* image, bool, std::string* out_uri,
                 void*) {
  if (image->bufferView >= 0 || image->image.empty()) return false;  // keep bufferView / original uri
  const std::string mime = image->mimeType.empty() ? sniff_mime(image->image.data(), image->image.size())
                                                   : image->mimeType;
  *out_uri = "data:" + mime + ";base64," + base64(image->image.data(), image->image.size());
  return true;
}

// ---------------------------------------------------------------------------
// Parsing (.gltf/.glb): container and JSON pre-checks, tinygltf, post-checks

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

struct Parsed {
  std::shared_ptr<tinygltf::Model> model;
  json root;
  std::vector<std::string> notes;
};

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

Status precheck_json(const std::string& F, const json& root, bool binary, std::uint64_t bin_size,
                     const LoadLimits& limits, const fs::path& base, std::vector<std::uint64_t>& buffer_lengths) {
  if (!root.is_object()) return make_error(F + ": the JSON root is not an object");
  auto array = [&](const char* key, const json*& out) -> Status {
    out = nullptr;
    const auto it = root.find(key);
    if (it == root.end()) return {};
    if (!it->is_array()) return make_error(F + ": " + key + " is not an array");
    out = &*it;
    return {};
  };
  if (const auto it = root.find("extensionsRequired"); it != root.end() && it->is_array()) {
    for (const json& e : *it) {
      if (!e.is_string()) continue;
      const std::string name = e.get<std::string>();
      if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
          name == "KHR_meshopt_compression")
        return make_error(F + ": extensionsRequired: " + name + " is not supported");
    }
  }
  const json* buffers = nullptr;
  if (auto s = array("buffers", buffers); !s) return s;
  if (buffers) {
    for (std::size_t i = 0; i < buffers->size(); ++i) {
      const json& b = (*buffers)[i];
      const std::string where = F + ": buffers[" + str(i) + "]: ";
      if (!b.is_object()) return make_error(where + "not an object");
      std::uint64_t length = 0;
      if (!get_index(b, "byteLength", length)) return make_error(where + "byteLength missing or not a non-negative integer");
      if (length > limits.max_buffer_bytes)
        return make_error(where + "byteLength " + str(length) + " exceeds the limit " + str(limits.max_buffer_bytes));
      const auto uri = b.find("uri");
      if (uri != b.end()) {
        if (!uri->is_string()) return make_error(where + "uri is not a string");
        const std::string u = uri->get<std::string>();
        if (auto why = uri_problem(u)) return make_error(where + "uri \"" + u.substr(0, 80) + "\" " + *why);
        if (auto held = data_uri_bytes(u); held && *held != length)
          return make_error(where + "data URI holds " + str(*held) + " bytes, byteLength " + str(length));
        if (!is_data_uri(u)) {
          // An external file in the asset's folder, exactly byteLength bytes
          // (what tinygltf requires; checked here to name the buffer).
          const fs::path file = base / percent_decode(u);
          std::error_code ec;
          if (!inside(base, file) || !fs::is_regular_file(file, ec))
            return make_error(where + "uri \"" + u.substr(0, 80) + "\": no such file in the asset's folder");
          const std::uintmax_t size = fs::file_size(file, ec);
          if (ec) return make_error(where + "uri \"" + u.substr(0, 80) + "\": cannot read (" + ec.message() + ")");
          if (size != length)
            return make_error(where + "byteLength " + str(length) + ", but the file \"" + u.substr(0, 80) + "\" has " +
                              str(size) + " bytes");
        }
      } else if (!binary) {
        return make_error(where + "no uri");
      } else if (i != 0) {
        return make_error(where + "no uri (only buffers[0] may be the GLB binary chunk)");
      } else if (length > bin_size) {
        return make_error(where + "byteLength " + str(length) + " exceeds the GLB binary chunk (" + str(bin_size) +
                          " bytes)");
      }
      buffer_lengths.push_back(length);
    }
  }
  const json* views = nullptr;
  if (auto s = array("bufferViews", views); !s) return s;
  if (views) {
    for (std::size_t i = 0; i < views->size(); ++i) {
      const json& v = (*views)[i];
      const std::string where = F + ": bufferViews[" + str(i) + "]: ";
      if (!v.is_object()) return make_error(where + "not an object");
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
    }
  }
  const json* images = nullptr;
  if (auto s = array("images", images); !s) return s;
  if (images) {
    for (std::size_t i = 0; i < images->size(); ++i) {
      const json& im = (*images)[i];
      const std::string where = F + ": images[" + str(i) + "]: ";
      if (!im.is_object()) return make_error(where + "not an object");
      if (const auto uri = im.find("uri"); uri != im.end()) {
        if (!uri->is_string()) return make_error(where + "uri is not a string");
        const std::string u = uri->get<std::string>();
        if (auto why = uri_problem(u)) return make_error(where + "uri \"" + u.substr(0, 80) + "\" " + *why);
      }
      if (im.contains("bufferView")) {
        std::uint64_t view = 0;
        if (!get_index(im, "bufferView", view) || !views || view >= views->size())
          return make_error(where + "bufferView missing or out of range");
      }
    }
  }
  // Accessors and the references to them (tinygltf's own messages name
  // neither the element nor the index).
  const json* accessors = nullptr;
  if (auto s = array("accessors", accessors); !s) return s;
  const std::size_t n_views = views ? views->size() : 0, n_accessors = accessors ? accessors->size() : 0;
  if (accessors) {
    for (std::size_t i = 0; i < accessors->size(); ++i) {
      const json& a = (*accessors)[i];
      const std::string where = F + ": accessors[" + str(i) + "]: ";
      if (!a.is_object()) return make_error(where + "not an object");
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
    }
  }
  const json* meshes = nullptr;
  if (auto s = array("meshes", meshes); !s) return s;
  if (meshes) {
    auto ref = [&](const json& o, const std::string& where) -> Status {
      if (!o.is_number_integer() || (!o.is_number_unsigned() && o.get<std::int64_t>() < 0))
        return make_error(where + ": accessor " + o.dump().substr(0, 40) + " is not a valid index");
      const std::uint64_t v = o.get<std::uint64_t>();
      if (v >= n_accessors)
        return make_error(where + ": accessor " + str(v) + " out of range (" + str(n_accessors) + " accessors)");
      return {};
    };
    for (std::size_t mi = 0; mi < meshes->size(); ++mi) {
      const json& mj = (*meshes)[mi];
      const std::string mw = F + ": meshes[" + str(mi) + "]";
      if (!mj.is_object()) return make_error(mw + ": not an object");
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
    }
  }
  return {};
}

Result<Parsed> parse_gltf(const fs::path& path, const LoadLimits& limits) {
  const std::string F = path.string();
  auto bytes = read_whole(path, std::numeric_limits<std::uint32_t>::max() - 1);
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
  for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = m.bufferViews[i];
    if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size() ||
        v.byteOffset > m.buffers[std::size_t(v.buffer)].data.size() ||
        v.byteLength > m.buffers[std::size_t(v.buffer)].data.size() - v.byteOffset)
      return make_error(F + ": bufferViews[" + str(i) + "]: outside its buffer");
  }
  return out;
}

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
Result<ElementView> accessor_view(const tinygltf::Model& m, long long index, const std::string& what) {
  if (index < 0 || static_cast<unsigned long long>(index) >= m.accessors.size())
    return make_error(what + ": accessor " + std::to_string(index) + " out of range (" + str(m.accessors.size()) +
                      " accessors)");
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  const std::string where = what + " accessors[" + std::to_string(index) + "]: ";
  if (a.sparse.isSparse) return make_error(where + "sparse accessors are not supported here");
  if (a.bufferView < 0) return make_error(where + "no bufferView");
  if (std::size_t(a.bufferView) >= m.bufferViews.size())
    return make_error(where + "bufferView " + std::to_string(a.bufferView) + " out of range (" +
                      str(m.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
  if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size())
    return make_error(where + "bufferViews[" + std::to_string(a.bufferView) + "]: buffer out of range");
  const tinygltf::Buffer& b = m.buffers[std::size_t(v.buffer)];
  if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
    return make_error(where + "bufferViews[" + std::to_string(a.bufferView) + "] exceeds its buffer");
  const std::size_t csize = component_size(a.componentType), ncomp = type_components(a.type);
  if (csize == 0) return make_error(where + "componentType " + std::to_string(a.componentType) + " invalid");
  if (ncomp == 0) return make_error(where + "type invalid");
  if (a.count == 0) return make_error(where + "count 0");
  const std::size_t elem = csize * ncomp;
  const std::size_t stride = v.byteStride ? v.byteStride : elem;
  if (stride < elem)
    return make_error(where + "byteStride " + str(stride) + " smaller than the element (" + str(elem) + " bytes)");
  std::size_t span = 0, end = 0;
  if (__builtin_mul_overflow(a.count - 1, stride, &span) || __builtin_add_overflow(span, elem, &span) ||
      __builtin_add_overflow(span, a.byteOffset, &end) || end > v.byteLength)
    return make_error(where + "count " + str(a.count) + " exceeds its buffer view (byteOffset " + str(a.byteOffset) +
                      ", stride " + str(stride) + ", byteLength " + str(v.byteLength) + ")");
  ElementView out;
  out.base = b.data.data() + v.byteOffset + a.byteOffset;
  out.stride = stride;
  out.count = a.count;
  out.component = a.componentType;
  out.components = ncomp;
  return out;
}

Status expect_format(const tinygltf::Model& m, long long index, const std::string& what, int component, int type) {
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  const std::string where = what + " accessors[" + std::to_string(index) + "]: ";
  if (a.componentType != component)
    return make_error(where + "componentType " + std::to_string(a.componentType) + " (" +
                      component_name(a.componentType) + "), expected " + std::to_string(component) + " (" +
                      component_name(component) + ")");
  if (a.type != type)
    return make_error(where + "type " + type_name(a.type) + ", expected " + type_name(type));
  if (a.normalized) return make_error(where + "normalized is not allowed here");
  return {};
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// Reads a FLOAT accessor of the given type; every value must be finite.
Result<std::vector<float>> read_floats(const tinygltf::Model& m, long long index, const std::string& what, int type) {
  auto view = accessor_view(m, index, what);
  if (!view) return view.error();
  if (auto s = expect_format(m, index, what, kFloat, type); !s) return s.error();
  const ElementView& e = view.value();
  std::vector<float> out(e.count * e.components);
  for (std::size_t i = 0; i < e.count; ++i)
    for (std::size_t c = 0; c < e.components; ++c) {
      const float f = load<float>(e.base + i * e.stride + c * 4);
      if (!std::isfinite(f))
        return make_error(what + " accessors[" + std::to_string(index) + "]: element " + str(i) + " is not finite");
      out[i * e.components + c] = f;
    }
  return out;
}

/// Reads an UNSIGNED_INT SCALAR accessor.
Result<std::vector<std::uint32_t>> read_u32(const tinygltf::Model& m, long long index, const std::string& what) {
  auto view = accessor_view(m, index, what);
  if (!view) return view.error();
  if (auto s = expect_format(m, index, what, kUInt, TINYGLTF_TYPE_SCALAR); !s) return s.error();
  const ElementView& e = view.value();
  std::vector<std::uint32_t> out(e.count);
  for (std::size_t i = 0; i < e.count; ++i) out[i] = load<std::uint32_t>(e.base + i * e.stride);
  return out;
}

/// Reads an index accessor (UNSIGNED_BYTE/SHORT/INT SCALAR).
Result<std::vector<std::uint32_t>> read_indices(const tinygltf::Model& m, long long index, const std::string& what) {
  auto view = accessor_view(m, index, what);
  if (!view) return view.error();
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  const std::string where = what + " accessors[" + std::to_string(index) + "]: ";
  if (a.type != TINYGLTF_TYPE_SCALAR) return make_error(where + "type " + type_name(a.type) + ", expected SCALAR");
  if (a.componentType != kUByte && a.componentType != kUShort && a.componentType != kUInt)
    return make_error(where + "componentType " + std::to_string(a.componentType) + " (" +
                      component_name(a.componentType) + "), expected UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  const ElementView& e = view.value();
  std::vector<std::uint32_t> out(e.count);
  for (std::size_t i = 0; i < e.count; ++i) {
    const unsigned char* p = e.base + i * e.stride;
    out[i] = a.componentType == kUByte ? *p : a.componentType == kUShort ? load<std::uint16_t>(p) : load<std::uint32_t>(p);
  }
  return out;
}

std::vector<std::uint32_t> compute_weld(const std::vector<Vec3>& positions) {
  struct Key {
    std::array<std::uint64_t, 3> bits;
    bool operator==(const Key&) const = default;
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull + (b >> 29);
      return std::size_t(h);
    }
  };
  auto bits = [](double d) {
    if (d == 0) d = 0;  // -0 and +0 are the same position
    std::uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
  };
  std::unordered_map<Key, std::uint32_t, Hash> first;
  first.reserve(positions.size());
  std::vector<std::uint32_t> weld(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    weld[i] = first.try_emplace(Key{{bits(p.x), bits(p.y), bits(p.z)}}, std::uint32_t(i)).first->second;
  }
  return weld;
}

std::string primitive_where(const std::string& F, std::size_t mi, std::size_t pi) {
  return F + ": meshes[" + str(mi) + "].primitives[" + str(pi) + "]";
}

/// Every triangle primitive of every mesh, checked and read.
Result<SourceScene> extract_primitives(const fs::path& path, Parsed& parsed) {
  const std::string F = path.string();
  const tinygltf::Model& m = *parsed.model;
  SourceScene scene;
  scene.path = path;
  scene.notes = parsed.notes;
  for (std::size_t mi = 0; mi < m.meshes.size(); ++mi) {
    const tinygltf::Mesh& mesh = m.meshes[mi];
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string where = primitive_where(F, mi, pi);
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES) {
        const char* name = mode_name(mode);
        scene.notes.push_back("mesh " + str(mi) + " primitive " + str(pi) + ": mode " +
                              (name ? std::string(name) : std::to_string(mode)) + " skipped");
        continue;
      }
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) return make_error(where + ": no POSITION attribute");
      const std::string pos_what = where + ": POSITION";
      auto pos_view = accessor_view(m, pos_it->second, pos_what);
      if (!pos_view) return pos_view.error();
      if (auto s = expect_format(m, pos_it->second, pos_what, kFloat, TINYGLTF_TYPE_VEC3); !s) return s.error();
      if (pos_view->count > std::numeric_limits<std::uint32_t>::max())
        return make_error(pos_what + " accessors[" + std::to_string(pos_it->second) + "]: too many vertices");

      SourcePrimitive sp;
      sp.name = "mesh " + str(mi) + (mesh.name.empty() ? "" : " (" + mesh.name + ")") + " primitive " + str(pi);
      sp.gltf_mesh = int(mi);
      sp.gltf_primitive = int(pi);
      const ElementView& pv = pos_view.value();
      sp.mesh.positions.resize(pv.count);
      for (std::size_t i = 0; i < pv.count; ++i) {
        const unsigned char* p = pv.base + i * pv.stride;
        const float x = load<float>(p), y = load<float>(p + 4), z = load<float>(p + 8);
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
          return make_error(pos_what + " accessors[" + std::to_string(pos_it->second) + "]: vertex " + str(i) +
                            " is not finite");
        sp.mesh.positions[i] = {x, y, z};
      }
      const std::size_t nv = pv.count;

      std::vector<std::uint32_t> indices;
      if (prim.indices >= 0) {
        const std::string idx_what = where + ": indices";
        auto idx = read_indices(m, prim.indices, idx_what);
        if (!idx) return idx.error();
        indices = std::move(idx.value());
        for (std::uint32_t v : indices)
          if (v >= nv)
            return make_error(idx_what + " accessors[" + std::to_string(prim.indices) + "]: index " + std::to_string(v) +
                              " out of range (" + str(nv) + " vertices)");
        if (indices.size() % 3 != 0)
          return make_error(idx_what + " accessors[" + std::to_string(prim.indices) + "]: count " +
                            str(indices.size()) + " is not a multiple of 3");
      } else {
        if (nv % 3 != 0)
          return make_error(pos_what + ": non-indexed primitive with " + str(nv) + " vertices (not a multiple of 3)");
        indices.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) indices[i] = std::uint32_t(i);
      }
      sp.mesh.triangles.resize(indices.size() / 3);
      for (std::size_t t = 0; t < sp.mesh.triangles.size(); ++t)
        sp.mesh.triangles[t] = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
      sp.weld = compute_weld(sp.mesh.positions);
      scene.primitives.push_back(std::move(sp));
    }
  }
  if (scene.primitives.empty()) return make_error(F + ": no triangle primitives");
  scene.document = parsed.model;
  return scene;
}

// ---------------------------------------------------------------------------
// Writing

/// Appends typed arrays to one buffer, one buffer view and one accessor each.
class BulkWriter {
 public:
  BulkWriter(tinygltf::Model& m, int buffer) : m_(m), buffer_(buffer) {}

  int add(const void* data, std::size_t bytes, std::size_t count, int component, int type, int target = 0) {
    std::vector<unsigned char>& d = m_.buffers[std::size_t(buffer_)].data;
    while (d.size() % 4 != 0) d.push_back(0);
    tinygltf::BufferView v;
    v.buffer = buffer_;
    v.byteOffset = d.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    d.insert(d.end(), p, p + bytes);
    m_.bufferViews.push_back(std::move(v));
    tinygltf::Accessor a;
    a.bufferView = int(m_.bufferViews.size() - 1);
    a.byteOffset = 0;
    a.componentType = component;
    a.count = count;
    a.type = type;
    m_.accessors.push_back(std::move(a));
    return int(m_.accessors.size() - 1);
  }
  int u32(const std::vector<std::uint32_t>& v, int target = 0) {
    return add(v.data(), v.size() * 4, v.size(), kUInt, TINYGLTF_TYPE_SCALAR, target);
  }
  int f32(const std::vector<float>& v, int type, int target = 0) {
    const std::size_t n = type_components(type);
    return add(v.data(), v.size() * 4, v.size() / n, kFloat, type, target);
  }
  void pad() {
    std::vector<unsigned char>& d = m_.buffers[std::size_t(buffer_)].data;
    while (d.size() % 4 != 0) d.push_back(0);
  }

 private:
  tinygltf::Model& m_;
  int buffer_;
};

std::vector<float> vertex_normals(const Mesh& mesh) {
  std::vector<double> acc(mesh.positions.size() * 3, 0.0);
  for (const Tri& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;  // 2 * area * normal
    for (std::uint32_t v : t) {
      acc[3 * v] += nx;
      acc[3 * v + 1] += ny;
      acc[3 * v + 2] += nz;
    }
  }
  std::vector<float> out(acc.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    double x = acc[3 * v], y = acc[3 * v + 1], z = acc[3 * v + 2];
    const double len = std::sqrt(x * x + y * y + z * z);
    if (!(len > 1e-300) || !std::isfinite(len)) {
      x = 0, y = 0, z = 1;
    } else {
      x /= len, y /= len, z /= len;
    }
    out[3 * v] = float(x), out[3 * v + 1] = float(y), out[3 * v + 2] = float(z);
  }
  return out;
}

/// A new document for scenes without one (OBJ input): one mesh with one
/// triangle primitive per scene primitive, POSITION (with min/max), NORMAL,
/// UNSIGNED_INT indices, one node per mesh, one scene.
tinygltf::Model build_model(const SourceScene& scene) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "rtmesh";
  m.buffers.emplace_back();
  BulkWriter w(m, 0);
  tinygltf::Scene s;
  for (const SourcePrimitive& sp : scene.primitives) {
    std::vector<float> pos(sp.mesh.positions.size() * 3);
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < sp.mesh.positions.size(); ++i) {
      const Vec3& p = sp.mesh.positions[i];
      pos[3 * i] = float(p.x), pos[3 * i + 1] = float(p.y), pos[3 * i + 2] = float(p.z);
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], double(pos[3 * i + c]));
        hi[c] = std::max(hi[c], double(pos[3 * i + c]));
      }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = w.f32(pos, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    m.accessors.back().minValues = lo;
    m.accessors.back().maxValues = hi;
    prim.attributes["NORMAL"] = w.f32(vertex_normals(sp.mesh), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    std::vector<std::uint32_t> idx;
    idx.reserve(sp.mesh.triangles.size() * 3);
    for (const Tri& t : sp.mesh.triangles) idx.insert(idx.end(), t.begin(), t.end());
    prim.indices = w.u32(idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Mesh mesh;
    mesh.name = sp.name;
    mesh.primitives.push_back(std::move(prim));
    m.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.mesh = int(m.meshes.size() - 1);
    m.nodes.push_back(std::move(node));
    s.nodes.push_back(int(m.nodes.size() - 1));
  }
  m.scenes.push_back(std::move(s));
  m.defaultScene = 0;
  return m;
}

Status check_baked(const SourcePrimitive& sp, const BakedMesh& b, const std::string& where) {
  const std::size_t nv = sp.mesh.positions.size();
  if (b.face_chart.size() != sp.mesh.triangles.size())
    return make_error(where + ": face_chart has " + str(b.face_chart.size()) + " entries for " +
                      str(sp.mesh.triangles.size()) + " triangles");
  if (b.charts.empty()) return make_error(where + ": no charts");
  if (b.charts.size() > std::size_t(std::numeric_limits<int>::max())) return make_error(where + ": too many charts");
  for (std::size_t c = 0; c < b.charts.size(); ++c) {
    const BakedChart& ch = b.charts[c];
    const std::string w = where + ": chart " + str(c);
    if (ch.uv.size() != 2 * ch.vertices.size())
      return make_error(w + ": " + str(ch.uv.size()) + " uv values for " + str(ch.vertices.size()) + " vertices");
    if (ch.weights.size() != ch.vertices.size())
      return make_error(w + ": " + str(ch.weights.size()) + " weights for " + str(ch.vertices.size()) + " vertices");
    for (std::uint32_t v : ch.vertices)
      if (v >= nv) return make_error(w + ": vertex " + std::to_string(v) + " out of range (" + str(nv) + " vertices)");
    for (std::uint32_t k : ch.boundary)
      if (k >= ch.vertices.size())
        return make_error(w + ": boundary index " + std::to_string(k) + " out of range (" + str(ch.vertices.size()) +
                          " chart vertices)");
    for (float f : ch.uv)
      if (!std::isfinite(f)) return make_error(w + ": uv not finite");
    for (float f : ch.weights)
      if (!std::isfinite(f)) return make_error(w + ": weight not finite");
  }
  for (std::uint32_t v : b.corners)
    if (v >= nv) return make_error(where + ": corner " + std::to_string(v) + " out of range (" + str(nv) + " vertices)");
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv}}) {
    if (values->empty()) continue;
    if (values->size() != nv)
      return make_error(where + ": " + key + " has " + str(values->size()) + " keys for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!((*values)[v] >= 0.0f && (*values)[v] <= 1.0f))
        return make_error(where + ": " + key + "[" + str(v) + "] not in [0, 1]");
  }
  for (std::size_t f = 0; f < b.face_chart.size(); ++f)
    if (b.face_chart[f] >= b.charts.size())
      return make_error(where + ": face_chart[" + str(f) + "] = " + std::to_string(b.face_chart[f]) + " out of range (" +
                        str(b.charts.size()) + " charts)");
  return {};
}

tinygltf::Value rtmesh_extras(BulkWriter& w, const BakedMesh& b) {
  std::vector<std::uint32_t> vert_off{0}, verts, bnd_off{0}, bnd;
  std::vector<float> uv, weights;
  tinygltf::Value::Array methods;
  for (const BakedChart& c : b.charts) {
    verts.insert(verts.end(), c.vertices.begin(), c.vertices.end());
    uv.insert(uv.end(), c.uv.begin(), c.uv.end());
    weights.insert(weights.end(), c.weights.begin(), c.weights.end());
    bnd.insert(bnd.end(), c.boundary.begin(), c.boundary.end());
    vert_off.push_back(std::uint32_t(verts.size()));
    bnd_off.push_back(std::uint32_t(bnd.size()));
    methods.emplace_back(c.method);
  }
  tinygltf::Value::Object o;
  o["version"] = tinygltf::Value(kVersion);
  o["chart_count"] = tinygltf::Value(int(b.charts.size()));
  o["chart_vertex_offsets"] = tinygltf::Value(w.u32(vert_off));
  // glTF accessors need count >= 1: empty arrays are left out (and read as empty).
  if (!verts.empty()) {
    o["chart_vertices"] = tinygltf::Value(w.u32(verts));
    o["chart_uv"] = tinygltf::Value(w.f32(uv, TINYGLTF_TYPE_VEC2));
    o["chart_weights"] = tinygltf::Value(w.f32(weights, TINYGLTF_TYPE_SCALAR));
  }
  o["boundary_offsets"] = tinygltf::Value(w.u32(bnd_off));
  if (!bnd.empty()) o["boundary"] = tinygltf::Value(w.u32(bnd));
  if (!b.corners.empty()) o["corners"] = tinygltf::Value(w.u32(b.corners));
  if (!b.face_chart.empty()) o["face_chart"] = tinygltf::Value(w.u32(b.face_chart));
  // Per-vertex LOD keys (FLOAT SCALAR, one per vertex), each only when present.
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv}})
    if (!values->empty()) o[key] = tinygltf::Value(w.f32(*values, TINYGLTF_TYPE_SCALAR));
  o["methods"] = tinygltf::Value(std::move(methods));
  return tinygltf::Value(std::move(o));
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

Status write_bytes_atomically(const fs::path& out, const std::string& bytes) {
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return make_error(out.string() + ": cannot write (" + std::generic_category().message(errno) + ")");
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return make_error(out.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    return make_error(out.string() + ": cannot rename into place (" + ec.message() + ")");
  }
  return {};
}

// ---------------------------------------------------------------------------
// Reading extras.rtmesh

/// Reads one primitive's extras.rtmesh from the JSON document.
Result<BakedMesh> read_rtmesh(const tinygltf::Model& m, const json& prim_json, const SourcePrimitive& sp,
                              const std::string& where) {
  const auto extras = prim_json.find("extras");
  if (extras == prim_json.end() || !extras->is_object() || !extras->contains("rtmesh"))
    return make_error(where + ": not a baked rtmesh asset (no extras.rtmesh)");
  const json& r = (*extras)["rtmesh"];
  const std::string X = where + ": extras.rtmesh";
  if (!r.is_object()) return make_error(X + ": not an object");

  const auto version = r.find("version");
  if (version == r.end()) return make_error(X + ".version: missing");
  if (!version->is_number_integer() || version->get<std::int64_t>() != kVersion)
    return make_error(X + ".version " + version->dump() + " unsupported (this reader knows " + std::to_string(kVersion) +
                      ")");
  const auto count_it = r.find("chart_count");
  if (count_it == r.end() || !count_it->is_number_integer() || count_it->get<std::int64_t>() < 0 ||
      count_it->get<std::int64_t>() > std::numeric_limits<std::int32_t>::max())
    return make_error(X + ".chart_count: missing or not a non-negative integer");
  const std::size_t n = count_it->get<std::size_t>();

  // An accessor key: absent -> nullopt; present -> a valid accessor index.
  auto key_index = [&](const char* key, bool required) -> Result<std::optional<long long>> {
    const auto it = r.find(key);
    if (it == r.end()) {
      if (required) return make_error(X + "." + key + ": missing");
      return std::optional<long long>{};
    }
    if (!it->is_number_integer() || it->get<std::int64_t>() < 0 ||
        std::uint64_t(it->get<std::int64_t>()) >= m.accessors.size())
      return make_error(X + "." + key + ": accessor " + it->dump() + " out of range (" + str(m.accessors.size()) +
                        " accessors)");
    return std::optional<long long>{it->get<std::int64_t>()};
  };
  auto u32s = [&](const char* key, bool required) -> Result<std::vector<std::uint32_t>> {
    auto idx = key_index(key, required);
    if (!idx) return idx.error();
    if (!idx.value()) return std::vector<std::uint32_t>{};
    return read_u32(m, *idx.value(), X + "." + key + ":");
  };
  auto f32s = [&](const char* key, bool required, int type) -> Result<std::vector<float>> {
    auto idx = key_index(key, required);
    if (!idx) return idx.error();
    if (!idx.value()) return std::vector<float>{};
    return read_floats(m, *idx.value(), X + "." + key + ":", type);
  };
  auto offsets = [&](const char* key, std::size_t data_count, const char* data_key) -> Result<std::vector<std::uint32_t>> {
    auto off = u32s(key, true);
    if (!off) return off.error();
    const std::vector<std::uint32_t>& o = off.value();
    if (o.size() != n + 1)
      return make_error(X + "." + key + ": " + str(o.size()) + " entries, expected chart_count + 1 = " + str(n + 1));
    if (o[0] != 0) return make_error(X + "." + key + ": first entry " + std::to_string(o[0]) + ", expected 0");
    for (std::size_t i = 1; i < o.size(); ++i)
      if (o[i] < o[i - 1]) return make_error(X + "." + key + ": decreasing at entry " + str(i));
    if (o.back() != data_count)
      return make_error(X + "." + key + ": last entry " + std::to_string(o.back()) + " but " + data_key + " has " +
                        str(data_count));
    return off;
  };

  auto verts = u32s("chart_vertices", false);
  if (!verts) return verts.error();
  auto uv = f32s("chart_uv", false, TINYGLTF_TYPE_VEC2);
  if (!uv) return uv.error();
  auto weights = f32s("chart_weights", false, TINYGLTF_TYPE_SCALAR);
  if (!weights) return weights.error();
  auto boundary = u32s("boundary", false);
  if (!boundary) return boundary.error();
  auto corners = u32s("corners", false);
  if (!corners) return corners.error();
  auto face_chart = u32s("face_chart", !sp.mesh.triangles.empty());
  if (!face_chart) return face_chart.error();

  const std::size_t total = verts->size();
  if (uv->size() != 2 * total)
    return make_error(X + ".chart_uv: " + str(uv->size() / 2) + " entries, chart_vertices has " + str(total));
  if (weights->size() != total)
    return make_error(X + ".chart_weights: " + str(weights->size()) + " entries, chart_vertices has " + str(total));
  auto vert_off = offsets("chart_vertex_offsets", total, "chart_vertices");
  if (!vert_off) return vert_off.error();
  auto bnd_off = offsets("boundary_offsets", boundary->size(), "boundary");
  if (!bnd_off) return bnd_off.error();

  const std::size_t nv = sp.mesh.positions.size();
  for (std::size_t i = 0; i < total; ++i)
    if ((*verts)[i] >= nv)
      return make_error(X + ".chart_vertices: entry " + str(i) + " = " + std::to_string((*verts)[i]) +
                        " out of range (" + str(nv) + " vertices)");
  for (std::size_t i = 0; i < corners->size(); ++i)
    if ((*corners)[i] >= nv)
      return make_error(X + ".corners: entry " + str(i) + " = " + std::to_string((*corners)[i]) + " out of range (" +
                        str(nv) + " vertices)");
  if (face_chart->size() != sp.mesh.triangles.size())
    return make_error(X + ".face_chart: " + str(face_chart->size()) + " entries for " + str(sp.mesh.triangles.size()) +
                      " triangles");
  for (std::size_t f = 0; f < face_chart->size(); ++f)
    if ((*face_chart)[f] >= n)
      return make_error(X + ".face_chart: entry " + str(f) + " = " + std::to_string((*face_chart)[f]) +
                        " out of range (" + str(n) + " charts)");

  std::vector<std::string> methods(n);
  if (const auto it = r.find("methods"); it != r.end()) {
    if (!it->is_array() || it->size() != n)
      return make_error(X + ".methods: expected an array of chart_count = " + str(n) + " strings");
    for (std::size_t c = 0; c < n; ++c) {
      if (!(*it)[c].is_string()) return make_error(X + ".methods[" + str(c) + "]: not a string");
      methods[c] = (*it)[c].get<std::string>();
    }
  }

  BakedMesh b;
  b.charts.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    BakedChart& ch = b.charts[c];
    const std::size_t v0 = (*vert_off)[c], v1 = (*vert_off)[c + 1];
    const std::size_t b0 = (*bnd_off)[c], b1 = (*bnd_off)[c + 1];
    ch.vertices.assign(verts->begin() + std::ptrdiff_t(v0), verts->begin() + std::ptrdiff_t(v1));
    ch.uv.assign(uv->begin() + std::ptrdiff_t(2 * v0), uv->begin() + std::ptrdiff_t(2 * v1));
    ch.weights.assign(weights->begin() + std::ptrdiff_t(v0), weights->begin() + std::ptrdiff_t(v1));
    ch.boundary.assign(boundary->begin() + std::ptrdiff_t(b0), boundary->begin() + std::ptrdiff_t(b1));
    for (std::size_t k = 0; k < ch.boundary.size(); ++k)
      if (ch.boundary[k] >= ch.vertices.size())
        return make_error(X + ".boundary: entry " + str(b0 + k) + " = " + std::to_string(ch.boundary[k]) +
                          " out of range (chart " + str(c) + " has " + str(ch.vertices.size()) + " vertices)");
    ch.method = std::move(methods[c]);
  }
  b.corners = std::move(corners.value());
  b.face_chart = std::move(face_chart.value());
  // LOD keys: optional, one FLOAT per vertex, each in [0, 1]. Curvature keys
  // are computed from the mesh when the asset has none.
  for (const auto& [key, values] : {std::pair{"lod_curvature", &b.lod_curvature}, std::pair{"lod_roi", &b.lod_roi},
                                    std::pair{"lod_subdiv", &b.lod_subdiv}}) {
    auto k = f32s(key, false, TINYGLTF_TYPE_SCALAR);
    if (!k) return k.error();
    if (k->empty()) continue;
    if (k->size() != nv)
      return make_error(X + "." + key + ": " + str(k->size()) + " entries for " + str(nv) + " vertices");
    for (std::size_t v = 0; v < nv; ++v)
      if (!((*k)[v] >= 0.0f && (*k)[v] <= 1.0f))
        return make_error(X + "." + key + ": entry " + str(v) + " = " + std::to_string((*k)[v]) + " not in [0, 1]");
    *values = std::move(k.value());
  }
  if (b.lod_curvature.empty()) {
    b.lod_curvature = curvature_keys(welded_mesh(sp));
    protect_keys(b, b.lod_curvature);
  }
  return b;
}

// ---------------------------------------------------------------------------
// Morph assets (extras.rtmesh.morph)

constexpr int kMorphVersion = 1;

std::vector<float> flat3(const std::vector<Vec3>& v) {
  std::vector<float> out;
  out.reserve(3 * v.size());
  for (const Vec3& p : v) out.push_back(float(p.x)), out.push_back(float(p.y)), out.push_back(float(p.z));
  return out;
}

void set_bounds(tinygltf::Model& m, int accessor, const std::vector<float>& xyz) {
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < xyz.size(); ++i)
    lo[i % 3] = std::min(lo[i % 3], double(xyz[i])), hi[i % 3] = std::max(hi[i % 3], double(xyz[i]));
  m.accessors[std::size_t(accessor)].minValues = lo;
  m.accessors[std::size_t(accessor)].maxValues = hi;
}

/// extras.rtmesh.morph, and morph target 0 (t = 1 positions and normals as
/// displacements) on the primitive.
tinygltf::Value morph_extras(BulkWriter& w, const MorphMesh& mm, tinygltf::Model& m, tinygltf::Primitive& prim,
                             std::size_t mesh_index) {
  const std::size_t nu = mm.position0.size();
  const std::vector<float> n0 = flat3(morph_vertex_normals(mm, false)), n1 = flat3(morph_vertex_normals(mm, true));
  std::vector<float> dp(3 * nu), dn(3 * nu);
  const std::vector<float> p0 = flat3(mm.position0), p1 = flat3(mm.position1);
  for (std::size_t i = 0; i < 3 * nu; ++i) dp[i] = p1[i] - p0[i], dn[i] = n1[i] - n0[i];
  prim.attributes["NORMAL"] = w.f32(n0, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int pos_target = w.f32(dp, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  set_bounds(m, pos_target, dp);
  const int nrm_target = w.f32(dn, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.targets.clear();
  prim.targets.push_back({{"POSITION", pos_target}, {"NORMAL", nrm_target}});
  m.meshes[mesh_index].weights = {0.0};

  std::vector<std::uint32_t> vert_off{0}, verts, bnd_off{0}, bnd;
  std::vector<float> uv0, uv1, w0, w1;
  for (const MorphChart& c : mm.charts) {
    verts.insert(verts.end(), c.vertices.begin(), c.vertices.end());
    uv0.insert(uv0.end(), c.uv0.begin(), c.uv0.end());
    uv1.insert(uv1.end(), c.uv1.begin(), c.uv1.end());
    w0.insert(w0.end(), c.weight0.begin(), c.weight0.end());
    w1.insert(w1.end(), c.weight1.begin(), c.weight1.end());
    bnd.insert(bnd.end(), c.boundary.begin(), c.boundary.end());
    vert_off.push_back(std::uint32_t(verts.size()));
    bnd_off.push_back(std::uint32_t(bnd.size()));
  }
  std::vector<std::uint32_t> dst_idx;
  for (const Tri& t : mm.destination_triangles) dst_idx.insert(dst_idx.end(), t.begin(), t.end());
  tinygltf::Value::Object o;
  o["version"] = tinygltf::Value(kMorphVersion);
  o["source_vertices"] = tinygltf::Value(int(mm.source_vertices));
  o["threshold"] = tinygltf::Value(double(mm.threshold));
  o["negative_weight"] = tinygltf::Value(double(mm.negative_weight));
  o["w_min0"] = tinygltf::Value(w.f32(mm.decide0, TINYGLTF_TYPE_SCALAR));
  o["w_min1"] = tinygltf::Value(w.f32(mm.decide1, TINYGLTF_TYPE_SCALAR));
  o["chart_count"] = tinygltf::Value(int(mm.charts.size()));
  o["chart_vertex_offsets"] = tinygltf::Value(w.u32(vert_off));
  o["chart_vertices"] = tinygltf::Value(w.u32(verts));
  o["chart_uv0"] = tinygltf::Value(w.f32(uv0, TINYGLTF_TYPE_VEC2));
  o["chart_uv1"] = tinygltf::Value(w.f32(uv1, TINYGLTF_TYPE_VEC2));
  o["chart_weight0"] = tinygltf::Value(w.f32(w0, TINYGLTF_TYPE_SCALAR));
  o["chart_weight1"] = tinygltf::Value(w.f32(w1, TINYGLTF_TYPE_SCALAR));
  o["boundary_offsets"] = tinygltf::Value(w.u32(bnd_off));
  if (!bnd.empty()) o["boundary"] = tinygltf::Value(w.u32(bnd));
  o["destination_vertex"] = tinygltf::Value(w.u32(mm.destination_vertex));
  o["destination_indices"] = tinygltf::Value(w.u32(dst_idx));
  if (!mm.corners.empty()) o["corners"] = tinygltf::Value(w.u32(mm.corners));
  tinygltf::Value::Object al;
  tinygltf::Value::Array rot, tr;
  for (double r : mm.alignment.rotation) rot.emplace_back(r);
  for (double t : mm.alignment.translation) tr.emplace_back(t);
  al["scale"] = tinygltf::Value(mm.alignment.scale);
  al["rotation"] = tinygltf::Value(std::move(rot));
  al["translation"] = tinygltf::Value(std::move(tr));
  o["alignment"] = tinygltf::Value(std::move(al));
  o["invalid_mappings"] = tinygltf::Value(int(mm.invalid_mappings));
  o["fade_ins"] = tinygltf::Value(int(mm.fade_ins));
  return tinygltf::Value(std::move(o));
}

Result<std::shared_ptr<const MorphMesh>> read_morph(const tinygltf::Model& m, const json& r, const SourcePrimitive& sp,
                                                    const tinygltf::Primitive& prim, const std::string& X) {
  if (!r.is_object()) return make_error(X + ": not an object");
  const auto version = r.find("version");
  if (version == r.end() || !version->is_number_integer() || version->get<std::int64_t>() != kMorphVersion)
    return make_error(X + ".version " + (version == r.end() ? std::string("missing") : version->dump()) +
                      " unsupported (this reader knows " + std::to_string(kMorphVersion) + ")");
  auto integer = [&](const char* key, std::int64_t lo, std::int64_t hi) -> Result<std::int64_t> {
    const auto it = r.find(key);
    if (it == r.end() || !it->is_number_integer() || it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi)
      return make_error(X + "." + key + ": missing or not an integer in [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
    return it->get<std::int64_t>();
  };
  auto number = [&](const char* key) -> Result<double> {
    const auto it = r.find(key);
    if (it == r.end() || !it->is_number() || !std::isfinite(it->get<double>()))
      return make_error(X + "." + key + ": missing or not a finite number");
    return it->get<double>();
  };
  auto accessor = [&](const char* key, bool required) -> Result<long long> {
    const auto it = r.find(key);
    if (it == r.end()) {
      if (required) return make_error(X + "." + key + ": missing");
      return -1LL;
    }
    if (!it->is_number_integer() || it->get<std::int64_t>() < 0 ||
        std::uint64_t(it->get<std::int64_t>()) >= m.accessors.size())
      return make_error(X + "." + key + ": accessor " + it->dump() + " out of range (" + str(m.accessors.size()) +
                        " accessors)");
    return static_cast<long long>(it->get<std::int64_t>());
  };
  auto u32s = [&](const char* key, bool required) -> Result<std::vector<std::uint32_t>> {
    auto a = accessor(key, required);
    if (!a) return a.error();
    if (*a < 0) return std::vector<std::uint32_t>{};
    return read_u32(m, *a, X + "." + key + ":");
  };
  auto f32s = [&](const char* key, int type) -> Result<std::vector<float>> {
    auto a = accessor(key, true);
    if (!a) return a.error();
    return read_floats(m, *a, X + "." + key + ":", type);
  };
  auto mm = std::make_shared<MorphMesh>();
  const std::size_t nu = sp.mesh.positions.size();
  auto sv = integer("source_vertices", 0, std::int64_t(nu));
  if (!sv) return sv.error();
  auto charts = integer("chart_count", 0, std::numeric_limits<std::int32_t>::max());
  if (!charts) return charts.error();
  auto thr = number("threshold");
  if (!thr) return thr.error();
  auto neg = number("negative_weight");
  if (!neg) return neg.error();
  mm->source_vertices = std::uint32_t(*sv);
  mm->threshold = float(*thr);
  mm->negative_weight = float(*neg);
  auto d0 = f32s("w_min0", TINYGLTF_TYPE_SCALAR);
  if (!d0) return d0.error();
  auto d1 = f32s("w_min1", TINYGLTF_TYPE_SCALAR);
  if (!d1) return d1.error();
  if (d0->size() != nu || d1->size() != nu)
    return make_error(X + ".w_min0/w_min1: " + str(d0->size()) + "/" + str(d1->size()) + " entries for " + str(nu) +
                      " vertices");
  mm->decide0 = std::move(d0.value());
  mm->decide1 = std::move(d1.value());
  // Positions: POSITION at t = 0, plus morph target 0's displacement.
  if (prim.targets.empty() || !prim.targets[0].count("POSITION"))
    return make_error(X + ": the primitive has no morph target 0 with POSITION");
  auto disp = read_floats(m, prim.targets[0].at("POSITION"), X + ": targets[0].POSITION:", TINYGLTF_TYPE_VEC3);
  if (!disp) return disp.error();
  if (disp->size() != 3 * nu)
    return make_error(X + ": targets[0].POSITION has " + str(disp->size() / 3) + " entries for " + str(nu) +
                      " vertices");
  mm->position0 = sp.mesh.positions;
  mm->position1.resize(nu);
  for (std::size_t v = 0; v < nu; ++v) {
    const Vec3 p = sp.mesh.positions[v];
    // As the GPU does it: float position + float displacement.
    mm->position1[v] = {double(float(p.x) + (*disp)[3 * v]), double(float(p.y) + (*disp)[3 * v + 1]),
                        double(float(p.z) + (*disp)[3 * v + 2])};
  }
  auto off = u32s("chart_vertex_offsets", true);
  if (!off) return off.error();
  auto verts = u32s("chart_vertices", true);
  if (!verts) return verts.error();
  auto uv0 = f32s("chart_uv0", TINYGLTF_TYPE_VEC2);
  if (!uv0) return uv0.error();
  auto uv1 = f32s("chart_uv1", TINYGLTF_TYPE_VEC2);
  if (!uv1) return uv1.error();
  auto w0 = f32s("chart_weight0", TINYGLTF_TYPE_SCALAR);
  if (!w0) return w0.error();
  auto w1 = f32s("chart_weight1", TINYGLTF_TYPE_SCALAR);
  if (!w1) return w1.error();
  auto boff = u32s("boundary_offsets", true);
  if (!boff) return boff.error();
  auto bnd = u32s("boundary", false);
  if (!bnd) return bnd.error();
  const std::size_t K = std::size_t(*charts), total = verts->size();
  auto check_offsets = [&](const std::vector<std::uint32_t>& o, std::size_t count, const char* key) -> Status {
    if (o.size() != K + 1 || o[0] != 0 || o.back() != count)
      return make_error(X + "." + key + ": expected chart_count + 1 = " + str(K + 1) + " entries from 0 to " +
                        str(count));
    for (std::size_t i = 1; i < o.size(); ++i)
      if (o[i] < o[i - 1]) return make_error(X + "." + key + ": decreasing at entry " + str(i));
    return {};
  };
  if (auto s = check_offsets(*off, total, "chart_vertex_offsets"); !s) return s.error();
  if (auto s = check_offsets(*boff, bnd->size(), "boundary_offsets"); !s) return s.error();
  if (uv0->size() != 2 * total || uv1->size() != 2 * total || w0->size() != total || w1->size() != total)
    return make_error(X + ": chart_uv0/uv1/weight0/weight1 do not match chart_vertices (" + str(total) + ")");
  for (std::size_t c = 0; c < K; ++c) {
    MorphChart ch;
    const std::size_t a = (*off)[c], b = (*off)[c + 1];
    ch.vertices.assign(verts->begin() + std::ptrdiff_t(a), verts->begin() + std::ptrdiff_t(b));
    ch.uv0.assign(uv0->begin() + std::ptrdiff_t(2 * a), uv0->begin() + std::ptrdiff_t(2 * b));
    ch.uv1.assign(uv1->begin() + std::ptrdiff_t(2 * a), uv1->begin() + std::ptrdiff_t(2 * b));
    ch.weight0.assign(w0->begin() + std::ptrdiff_t(a), w0->begin() + std::ptrdiff_t(b));
    ch.weight1.assign(w1->begin() + std::ptrdiff_t(a), w1->begin() + std::ptrdiff_t(b));
    ch.boundary.assign(bnd->begin() + std::ptrdiff_t((*boff)[c]), bnd->begin() + std::ptrdiff_t((*boff)[c + 1]));
    mm->charts.push_back(std::move(ch));
  }
  auto dv = u32s("destination_vertex", true);
  if (!dv) return dv.error();
  auto di = u32s("destination_indices", true);
  if (!di) return di.error();
  if (di->size() % 3 != 0) return make_error(X + ".destination_indices: count not a multiple of 3");
  mm->destination_vertex = std::move(dv.value());
  for (std::size_t i = 0; i < di->size(); i += 3) mm->destination_triangles.push_back({(*di)[i], (*di)[i + 1], (*di)[i + 2]});
  auto corners = u32s("corners", false);
  if (!corners) return corners.error();
  mm->corners = std::move(corners.value());
  mm->source_triangles = sp.mesh.triangles;
  if (const auto al = r.find("alignment"); al != r.end() && al->is_object()) {
    const auto sc = al->find("scale");
    const auto rot = al->find("rotation");
    const auto tr = al->find("translation");
    if (sc != al->end() && sc->is_number()) mm->alignment.scale = sc->get<double>();
    if (rot != al->end() && rot->is_array() && rot->size() == 9)
      for (std::size_t i = 0; i < 9; ++i)
        if ((*rot)[i].is_number()) mm->alignment.rotation[i] = (*rot)[i].get<double>();
    if (tr != al->end() && tr->is_array() && tr->size() == 3)
      for (std::size_t i = 0; i < 3; ++i)
        if ((*tr)[i].is_number()) mm->alignment.translation[i] = (*tr)[i].get<double>();
  }
  if (const auto it = r.find("invalid_mappings"); it != r.end() && it->is_number_unsigned())
    mm->invalid_mappings = it->get<std::size_t>();
  if (const auto it = r.find("fade_ins"); it != r.end() && it->is_number_unsigned())
    mm->fade_ins = it->get<std::size_t>();
  if (auto s = check_morph(*mm, X.substr(0, X.size() - std::string(": extras.rtmesh.morph").size())); !s)
    return s.error();
  return std::shared_ptr<const MorphMesh>(std::move(mm));
}

bool is_gltf_extension(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".gltf" || e == ".glb";
}

}  // namespace

// ---------------------------------------------------------------------------

std::uint64_t default_max_buffer_bytes() {
  constexpr std::uint64_t kDefault = 1ull << 30;
  const char* env = std::getenv("RTMESH_MAX_BUFFER_BYTES");
  if (!env || !*env) return kDefault;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(env, &end, 10);
  if (errno != 0 || *end != '\0' || v == 0 || env[0] == '-') return kDefault;
  return v;
}

Result<SourceScene> load_source(const std::filesystem::path& path, const LoadLimits& limits) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") {
    auto mesh = load_obj(path);
    if (!mesh) return mesh.error();
    SourceScene scene;
    scene.path = path;
    SourcePrimitive sp;
    sp.name = path.filename().string();
    sp.mesh = std::move(mesh.value());
    sp.weld = compute_weld(sp.mesh.positions);
    scene.primitives.push_back(std::move(sp));
    return scene;
  }
  if (!is_gltf_extension(path))
    return make_error(path.string() + ": unknown mesh format '" + ext + "' (expected .obj, .gltf or .glb)");
  auto parsed = parse_gltf(path, limits);
  if (!parsed) return parsed.error();
  return extract_primitives(path, parsed.value());
}

Mesh welded_mesh(const SourcePrimitive& primitive) {
  Mesh out;
  out.positions = primitive.mesh.positions;
  out.triangles = primitive.mesh.triangles;
  if (primitive.weld.size() != primitive.mesh.positions.size()) return out;
  for (Tri& t : out.triangles)
    for (std::uint32_t& v : t)
      if (v < primitive.weld.size()) v = primitive.weld[v];
  return out;
}

static Status write_asset_impl(const SourceScene& scene, std::span<const BakedMesh> baked,
                               const std::filesystem::path& out, const MorphMesh* morph) {
  const std::string O = out.string();
  const std::string ext = lower(out.extension().string());
  if (ext != ".gltf" && ext != ".glb") return make_error(O + ": output must end in .gltf or .glb");
  const bool binary = ext == ".glb";
  if (!scene.path.empty() && same_file(out, scene.path))
    return make_error(O + ": refusing to overwrite the input file");
  if (baked.size() != scene.primitives.size())
    return make_error(O + ": " + str(baked.size()) + " baked meshes for " + str(scene.primitives.size()) +
                      " primitives");
  for (std::size_t i = 0; i < baked.size(); ++i)
    if (auto s = check_baked(scene.primitives[i], baked[i], O + ": primitive " + str(i) + " (" +
                                                                  scene.primitives[i].name + ")");
        !s)
      return s;

  tinygltf::Model m;
  std::vector<std::pair<int, int>> where(scene.primitives.size());
  if (scene.document) {
    m = *std::static_pointer_cast<const tinygltf::Model>(scene.document);
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
      const SourcePrimitive& sp = scene.primitives[i];
      const std::string w = O + ": primitive " + str(i) + " (" + sp.name + ")";
      if (sp.gltf_mesh < 0 || std::size_t(sp.gltf_mesh) >= m.meshes.size() || sp.gltf_primitive < 0 ||
          std::size_t(sp.gltf_primitive) >= m.meshes[std::size_t(sp.gltf_mesh)].primitives.size())
        return make_error(w + ": not in the source document");
      const tinygltf::Primitive& prim = m.meshes[std::size_t(sp.gltf_mesh)].primitives[std::size_t(sp.gltf_primitive)];
      const auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end() || pos->second < 0 || std::size_t(pos->second) >= m.accessors.size() ||
          m.accessors[std::size_t(pos->second)].count != sp.mesh.positions.size())
        return make_error(w + ": does not match the source document's POSITION");
      if (prim.extras.Type() != tinygltf::NULL_TYPE && !prim.extras.IsObject())
        return make_error(w + ": extras is not an object");
      where[i] = {sp.gltf_mesh, sp.gltf_primitive};
    }
  } else {
    m = build_model(scene);
    for (std::size_t i = 0; i < scene.primitives.size(); ++i) where[i] = {int(i), 0};
  }

  // One buffer holds all rtmesh data: for .glb the binary chunk (buffers[0],
  // the original data first), for .gltf a new embedded buffer.
  int target = 0;
  if (binary) {
    // A GLB has one binary chunk and should hold no data: URIs (the
    // validator warns): every buffer is merged into buffers[0], and images
    // outside buffer views move into it too.
    if (m.buffers.empty()) m.buffers.emplace_back();
    std::vector<std::size_t> base(m.buffers.size(), 0);
    std::vector<unsigned char>& d0 = m.buffers[0].data;
    for (std::size_t i = 1; i < m.buffers.size(); ++i) {
      while (d0.size() % 4 != 0) d0.push_back(0);
      base[i] = d0.size();
      d0.insert(d0.end(), m.buffers[i].data.begin(), m.buffers[i].data.end());
    }
    for (tinygltf::BufferView& v : m.bufferViews) {
      v.byteOffset += base[std::size_t(v.buffer)];
      v.buffer = 0;
    }
    m.buffers.resize(1);
    m.buffers[0].uri.clear();  // its data is in memory: it becomes the BIN chunk
    for (tinygltf::Image& im : m.images) {
      if (im.bufferView >= 0 || im.image.empty()) continue;
      while (d0.size() % 4 != 0) d0.push_back(0);
      tinygltf::BufferView v;
      v.buffer = 0;
      v.byteOffset = d0.size();
      v.byteLength = im.image.size();
      d0.insert(d0.end(), im.image.begin(), im.image.end());
      m.bufferViews.push_back(std::move(v));
      im.bufferView = int(m.bufferViews.size() - 1);
      if (im.mimeType.empty()) im.mimeType = sniff_mime(im.image.data(), im.image.size());
      im.uri.clear();
      im.image.clear();
    }
  } else {
    tinygltf::Buffer b;
    b.name = "rtmesh";
    m.buffers.push_back(std::move(b));
    target = int(m.buffers.size() - 1);
  }
  BulkWriter w(m, target);
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    tinygltf::Primitive& prim = m.meshes[std::size_t(where[i].first)].primitives[std::size_t(where[i].second)];
    if (!prim.attributes.count("NORMAL") && !morph)  // a morph writes its own (both ends)
      prim.attributes["NORMAL"] =
          w.f32(vertex_normals(scene.primitives[i].mesh), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Value::Object extras;
    if (prim.extras.IsObject())
      for (const std::string& k : prim.extras.Keys()) extras[k] = prim.extras.Get(k);
    extras["rtmesh"] = rtmesh_extras(w, baked[i]);
    if (morph) {
      tinygltf::Value::Object rt = extras["rtmesh"].Get<tinygltf::Value::Object>();
      rt["morph"] = morph_extras(w, *morph, m, prim, std::size_t(where[i].first));
      extras["rtmesh"] = tinygltf::Value(std::move(rt));
    }
    prim.extras = tinygltf::Value(std::move(extras));
  }
  w.pad();
  if (binary && m.buffers[0].data.size() > std::numeric_limits<std::uint32_t>::max() - (1u << 20))
    return make_error(O + ": the binary chunk would exceed 4 GiB");

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(&embed_image, nullptr);
  bool ok = false;
  try {
    ok = writer.WriteGltfSceneToStream(&m, os, /*prettyPrint=*/!binary, binary);
  } catch (const std::exception& e) {
    return make_error(O + ": " + one_line(e.what()));
  }
  if (!ok || !os) return make_error(O + ": serialization failed");
  return write_bytes_atomically(out, os.str());
}

Status write_asset(const SourceScene& scene, std::span<const BakedMesh> baked, const std::filesystem::path& out) {
  return write_asset_impl(scene, baked, out, nullptr);
}

Status write_morph_asset(const MorphMesh& morph, const std::filesystem::path& out) {
  if (auto s = check_morph(morph, out.string()); !s) return s;
  SourceScene scene;
  SourcePrimitive sp;
  sp.name = "morph";
  sp.mesh.positions = morph.position0;
  sp.mesh.triangles = morph.source_triangles;
  sp.weld.resize(sp.mesh.positions.size());
  for (std::uint32_t i = 0; i < sp.weld.size(); ++i) sp.weld[i] = i;  // union vertices are distinct on purpose
  scene.primitives.push_back(std::move(sp));
  const BakedMesh baked = morph_source_baked(morph);
  return write_asset_impl(scene, std::span<const BakedMesh>(&baked, 1), out, &morph);
}

Result<Asset> load_asset(const std::filesystem::path& path, const LoadLimits& limits) {
  if (!is_gltf_extension(path)) return make_error(path.string() + ": not a glTF asset (expected .gltf or .glb)");
  auto parsed = parse_gltf(path, limits);
  if (!parsed) return parsed.error();
  auto scene = extract_primitives(path, parsed.value());
  if (!scene) return scene.error();
  const tinygltf::Model& m = *parsed->model;
  const json& meshes = parsed->root.at("meshes");  // present and aligned (checked in parse_gltf)
  Asset asset;
  asset.path = path;
  for (SourcePrimitive& sp : scene->primitives) {
    const std::string where =
        primitive_where(path.string(), std::size_t(sp.gltf_mesh), std::size_t(sp.gltf_primitive));
    const json& prim_json = meshes.at(std::size_t(sp.gltf_mesh)).at("primitives").at(std::size_t(sp.gltf_primitive));
    auto baked = read_rtmesh(m, prim_json, sp, where);
    if (!baked) return baked.error();
    std::shared_ptr<const MorphMesh> morph;
    const json& rj = prim_json.at("extras").at("rtmesh");  // present (read_rtmesh checked)
    if (rj.contains("morph")) {
      const tinygltf::Primitive& prim =
          m.meshes[std::size_t(sp.gltf_mesh)].primitives[std::size_t(sp.gltf_primitive)];
      auto mm = read_morph(m, rj["morph"], sp, prim, where + ": extras.rtmesh.morph");
      if (!mm) return mm.error();
      morph = std::move(mm.value());
    }
    asset.primitives.push_back(AssetPrimitive{std::move(sp), std::move(baked.value()), std::move(morph)});
  }
  return asset;
}

}  // namespace rtm
