// glTF accessors (asset part): names and sizes of component types, checked
// views of accessor bytes, typed reads, and the writer's bulk appender.
#include "gltf_internal.h"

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

Result<std::vector<float>> read_attribute(const tinygltf::Model& m, long long index, const std::string& what,
                                          std::size_t count, std::initializer_list<int> types,
                                          std::size_t out_components, bool allow_normalized) {
  auto view = accessor_view(m, index, what);
  if (!view) return view.error();
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  const std::string where = what + " accessors[" + std::to_string(index) + "]: ";
  if (std::find(types.begin(), types.end(), a.type) == types.end())
    return make_error(where + "type " + type_name(a.type) + " is not allowed for this attribute");
  const bool normalized_int = (a.componentType == kUByte || a.componentType == kUShort) && a.normalized;
  if (a.componentType != kFloat && !(allow_normalized && normalized_int))
    return make_error(where + "componentType " + std::to_string(a.componentType) + " (" +
                      component_name(a.componentType) + ")" + (a.normalized ? "" : " not normalized") +
                      ", expected FLOAT" + (allow_normalized ? " or normalized UNSIGNED_BYTE/UNSIGNED_SHORT" : ""));
  const ElementView& e = view.value();
  if (e.count != count)
    return make_error(where + "count " + str(e.count) + ", expected " + str(count) + " (the POSITION count)");
  std::vector<float> out(e.count * out_components, 1.0f);
  const std::size_t n = std::min(e.components, out_components);
  for (std::size_t i = 0; i < e.count; ++i) {
    const unsigned char* p = e.base + i * e.stride;
    for (std::size_t c = 0; c < n; ++c) {
      float f;
      if (a.componentType == kFloat)
        f = load<float>(p + 4 * c);
      else if (a.componentType == kUByte)
        f = float(p[c]) / 255.0f;
      else
        f = float(load<std::uint16_t>(p + 2 * c)) / 65535.0f;
      if (!std::isfinite(f))
        return make_error(where + "element " + str(i) + " is not finite");
      out[i * out_components + c] = f;
    }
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


int BulkWriter::add(const void* data, std::size_t bytes, std::size_t count, int component, int type, int target) {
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

void BulkWriter::pad() {
  std::vector<unsigned char>& d = m_.buffers[std::size_t(buffer_)].data;
  while (d.size() % 4 != 0) d.push_back(0);
}

Status ExtrasReader::version(int expected) const {
  const auto v = r_.find("version");
  if (v == r_.end()) return make_error(where_ + ".version: missing");
  if (!v->is_number_integer() || v->get<std::int64_t>() != expected)
    return make_error(where_ + ".version " + v->dump() + " unsupported (this reader knows " + std::to_string(expected) +
                      ")");
  return {};
}

Result<std::int64_t> ExtrasReader::integer(const char* key, std::int64_t lo, std::int64_t hi) const {
  const auto it = r_.find(key);
  if (it == r_.end() || !it->is_number_integer() || it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi)
    return make_error(where_ + "." + key + ": missing or not an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  return it->get<std::int64_t>();
}

Result<double> ExtrasReader::number(const char* key) const {
  const auto it = r_.find(key);
  if (it == r_.end() || !it->is_number() || !std::isfinite(it->get<double>()))
    return make_error(where_ + "." + key + ": missing or not a finite number");
  return it->get<double>();
}

Result<std::optional<long long>> ExtrasReader::accessor(const char* key, bool required) const {
  const auto it = r_.find(key);
  if (it == r_.end()) {
    if (required) return make_error(where_ + "." + key + ": missing");
    return std::optional<long long>{};
  }
  if (!it->is_number_integer() || it->get<std::int64_t>() < 0 ||
      std::uint64_t(it->get<std::int64_t>()) >= m_.accessors.size())
    return make_error(where_ + "." + key + ": accessor " + it->dump() + " out of range (" + str(m_.accessors.size()) +
                      " accessors)");
  return std::optional<long long>{it->get<std::int64_t>()};
}

Result<std::vector<std::uint32_t>> ExtrasReader::u32s(const char* key, bool required) const {
  auto idx = accessor(key, required);
  if (!idx) return idx.error();
  if (!idx.value()) return std::vector<std::uint32_t>{};
  return read_u32(m_, *idx.value(), where_ + "." + key + ":");
}

Result<std::vector<float>> ExtrasReader::f32s(const char* key, bool required, int type) const {
  auto idx = accessor(key, required);
  if (!idx) return idx.error();
  if (!idx.value()) return std::vector<float>{};
  return read_floats(m_, *idx.value(), where_ + "." + key + ":", type);
}

Result<std::vector<std::uint32_t>> ExtrasReader::offsets(const char* key, std::size_t charts, std::size_t data_count,
                                                         const char* data_key) const {
  auto off = u32s(key, true);
  if (!off) return off.error();
  const std::vector<std::uint32_t>& o = off.value();
  const std::string K = where_ + "." + key + ": ";
  if (o.size() != charts + 1)
    return make_error(K + str(o.size()) + " entries, expected chart_count + 1 = " + str(charts + 1));
  if (o[0] != 0) return make_error(K + "first entry " + std::to_string(o[0]) + ", expected 0");
  for (std::size_t i = 1; i < o.size(); ++i)
    if (o[i] < o[i - 1]) return make_error(K + "decreasing at entry " + str(i));
  if (o.back() != data_count)
    return make_error(K + "last entry " + std::to_string(o.back()) + " but " + data_key + " has " + str(data_count));
  return off;
}

}  // namespace rtm::gltf_io
