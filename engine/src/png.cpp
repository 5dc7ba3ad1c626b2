// PNG output through stb_image_write; the one translation unit with its implementation.
#include "engine/target.h"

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
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace rtm::engine {

Status write_png(const CpuImage& image, const std::string& path) {
  if (image.width == 0 || image.height == 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    return make_error("write_png: empty image or pixel count does not match width x height");
  const int stride = static_cast<int>(image.width * 4);
  if (!stbi_write_png(path.c_str(), static_cast<int>(image.width), static_cast<int>(image.height), 4,
                      image.rgba.data(), stride))
    return make_error("write_png: cannot write " + path);
  return {};
}

}  // namespace rtm::engine
