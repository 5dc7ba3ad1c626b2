// The file-system sandbox of the glTF reader: URI rules, tinygltf's file and
// image callbacks, the buffer size limit.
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
  auto data = read_file(p, ctx->max_bytes);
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

}  // namespace rtm::gltf_io

namespace rtm {

using namespace gltf_io;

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

}  // namespace rtm
