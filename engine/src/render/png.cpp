// PNG output, PNG and JPEG input (files and glTF images) through stb_image_write / stb_image; the one translation unit with their implementations.
#include "engine/render/target.h"

#include <cstdint>
#include <span>
#include <string>

#include "rt_mesh/asset/file_io.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace rtm::engine {

Status write_png(const CpuImage& image, const std::string& path) {
  if (image.width == 0 || image.height == 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    return make_error("write_png: empty image or pixel count does not match width x height");
  const int stride = static_cast<int>(image.width * 4);
  std::string bytes;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &bytes, static_cast<int>(image.width), static_cast<int>(image.height), 4,
                              image.rgba.data(), stride))
    return make_error(path + ": PNG encoding failed");
  return write_file_atomically(path, bytes);  // never a half-written PNG
}

namespace {
/// Takes stb_image's RGBA8 pixels (and frees them).
CpuImage take_pixels(stbi_uc* data, int w, int h) {
  CpuImage img;
  img.width = static_cast<uint32_t>(w);
  img.height = static_cast<uint32_t>(h);
  img.rgba.assign(data, data + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  stbi_image_free(data);
  return img;
}
}  // namespace

Result<CpuImage> read_png(const std::string& path) {
  int w = 0, h = 0, n = 0;
  stbi_uc* data = stbi_load(path.c_str(), &w, &h, &n, 4);
  if (!data) return make_error("read_png: " + path + ": " + (stbi_failure_reason() ? stbi_failure_reason() : "cannot read"));
  return take_pixels(data, w, h);
}

Result<CpuImage> decode_image(std::span<const uint8_t> bytes, const std::string& what) {
  // stb_image takes an int length; a PNG or JPEG over 2 GiB is refused.
  if (bytes.empty() || bytes.size() > std::size_t(INT32_MAX)) return make_error(what + ": empty or too large");
  const bool png = bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G';
  const bool jpeg = bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
  if (!png && !jpeg) return make_error(what + ": not a PNG or JPEG image (this renderer decodes only those)");
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n) || w <= 0 || h <= 0)
    return make_error(what + ": " + (stbi_failure_reason() ? stbi_failure_reason() : "cannot decode"));
  if (std::uint64_t(w) * std::uint64_t(h) > (std::uint64_t(1) << 26))  // 64 Mpixel
    return make_error(what + ": " + std::to_string(w) + "x" + std::to_string(h) + " is too large");
  stbi_uc* data = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 4);
  if (!data) return make_error(what + ": " + (stbi_failure_reason() ? stbi_failure_reason() : "cannot decode"));
  return take_pixels(data, w, h);
}

}  // namespace rtm::engine
