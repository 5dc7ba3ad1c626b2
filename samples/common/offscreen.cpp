// The picture tools' offscreen helpers (offscreen.h).
#include "offscreen.h"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/render/mesh.h"
#include "rt_mesh/core/mesh.h"

namespace sample {

using namespace rtm::engine;

Offscreen::~Offscreen() {
  target = OffscreenTarget{};
  renderer.reset();
  if (device) (void)device->wait_idle();
  device.reset();
  context.reset();
}

rtm::Result<Offscreen> make_offscreen(std::uint32_t width, std::uint32_t height, const ContextOptions& options) {
  Offscreen o;
  auto ctx = Context::create(options);
  if (!ctx) return ctx.error();
  o.context = std::move(ctx).value();
  auto dev = Device::create(*o.context);
  if (!dev) return dev.error();
  o.device = std::move(dev).value();
  auto ren = Renderer::create(*o.device);
  if (!ren) return ren.error();
  o.renderer = std::move(ren).value();
  auto target = o.renderer->create_target(width, height);
  if (!target) return target.error();
  o.target = std::move(target).value();
  return o;
}

rtm::Result<CpuImage> render_mesh(Offscreen& o, std::span<const MeshVertex> vertices,
                                  std::span<const std::uint32_t> indices, const DrawParams& params) {
  auto gpu = upload_mesh(*o.device, vertices, indices);
  if (!gpu) return gpu.error();
  auto drawn = o.renderer->draw_indexed(o.target, *gpu, params);
  if (!drawn) return drawn.error();
  auto img = o.renderer->read_back(o.target);
  if (!img) return img.error();
  if (rtm::Status s = o.device->wait_idle(); !s) return s.error();
  return img;
}

std::vector<MeshVertex> smooth_vertices(std::span<const rtm::Vec3> positions, std::span<const rtm::Tri> triangles,
                                        std::span<const std::uint32_t> chart) {
  const std::vector<rtm::Vec3> normals = rtm::vertex_normals(positions, triangles);
  std::vector<MeshVertex> out(positions.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    out[v].position = out[v].target = gv(positions[v]);
    out[v].normal = out[v].target_normal = gv(normals[v]);
    out[v].chart = v < chart.size() ? chart[v] : 0u;
  }
  return out;
}

PanelStrip::PanelStrip(std::uint32_t panel_width, std::uint32_t height, std::uint32_t panels)
    : panel_width_(panel_width), panels_(panels) {
  image_.width = panel_width * panels;
  image_.height = height;
  image_.rgba.assign(std::size_t(image_.width) * height * 4, 0);
}

void PanelStrip::put(std::uint32_t index, const CpuImage& img) {
  for (std::uint32_t y = 0; y < image_.height && y < img.height; ++y)
    std::memcpy(&image_.rgba[(std::size_t(y) * image_.width + std::size_t(index) * panel_width_) * 4],
                &img.rgba[std::size_t(y) * img.width * 4], std::size_t(std::min(img.width, panel_width_)) * 4);
}

const CpuImage& PanelStrip::finish() {
  for (std::uint32_t k = 1; k < panels_; ++k)
    for (std::uint32_t y = 0; y < image_.height; ++y) {
      std::uint8_t* px = &image_.rgba[(std::size_t(y) * image_.width + std::size_t(k) * panel_width_) * 4];
      px[0] = px[1] = px[2] = 180, px[3] = 255;
    }
  return image_;
}

rtm::Status PanelStrip::write(const std::string& path) {
  const CpuImage& image = finish();
  if (rtm::Status s = write_png(image, path); !s) return s;
  std::printf("wrote %s (%ux%u)\n", path.c_str(), image.width, image.height);
  return {};
}

BoxView box_view(glm::vec3 lo, glm::vec3 hi, glm::vec3 dir) {
  const glm::vec3 center = (lo + hi) * 0.5f;
  const float radius = glm::length(hi - lo) * 0.5f;
  dir = glm::normalize(dir);
  const float fov = glm::radians(35.0f);
  const float dist = radius / std::sin(fov / 2) * 1.02f;
  const glm::vec3 up = std::abs(dir.y) > 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  BoxView v;
  v.view_proj = view_projection(center + dir * dist, center, up, fov, 1.0f, dist * 0.05f, dist * 4.0f);
  v.light_dir = glm::normalize(-dir + glm::vec3(0.3f, -0.4f, 0.0f));
  return v;
}

}  // namespace sample
