// samples/common/offscreen.h — what the picture tools (lod_strip,
// morph_strip) share: an offscreen engine on lavapipe, a frame of a static
// mesh, a strip of panels, and a camera that frames a box.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/gpu/context.h"
#include "engine/gpu/device.h"
#include "engine/render/pipeline.h"
#include "engine/render/renderer.h"
#include "engine/render/target.h"
#include "rt_mesh/core/math.h"
#include "rt_mesh/core/result.h"

namespace sample {

/// Context, device, renderer and one color target, destroyed in that
/// order's reverse.
struct Offscreen {
  std::unique_ptr<rtm::engine::Context> context;
  std::unique_ptr<rtm::engine::Device> device;
  std::unique_ptr<rtm::engine::Renderer> renderer;
  rtm::engine::OffscreenTarget target;
  Offscreen() = default;
  Offscreen(Offscreen&&) = default;
  Offscreen& operator=(Offscreen&&) = default;
  ~Offscreen();
};
rtm::Result<Offscreen> make_offscreen(std::uint32_t width, std::uint32_t height,
                                      const rtm::engine::ContextOptions& options = {});

/// One frame of a static mesh (uploaded for this frame, retired after it).
rtm::Result<rtm::engine::CpuImage> render_mesh(Offscreen& o, std::span<const rtm::engine::MeshVertex> vertices,
                                               std::span<const std::uint32_t> indices,
                                               const rtm::engine::DrawParams& params);

/// Smooth-shaded vertices: area-weighted normals of `triangles`
/// (rtm::vertex_normals), no morph target, `chart` (or 0) per vertex.
std::vector<rtm::engine::MeshVertex> smooth_vertices(std::span<const rtm::Vec3> positions,
                                                     std::span<const rtm::Tri> triangles,
                                                     std::span<const std::uint32_t> chart = {});

/// A row of `panels` images of panel_width x height with thin grey lines
/// between them.
class PanelStrip {
 public:
  PanelStrip(std::uint32_t panel_width, std::uint32_t height, std::uint32_t panels);
  /// Copies `image` (panel_width x height) into panel `index`.
  void put(std::uint32_t index, const rtm::engine::CpuImage& image);
  /// The strip with its separators drawn.
  const rtm::engine::CpuImage& finish();
  /// finish(), then a PNG at `path`, and "wrote PATH (WxH)" on stdout.
  rtm::Status write(const std::string& path);

 private:
  std::uint32_t panel_width_, panels_;
  rtm::engine::CpuImage image_;
};

/// A camera looking at the box [lo, hi] from direction `dir` (35 degree
/// field of view, the box's bounding sphere filling the image), with a light
/// from about the same side.
struct BoxView {
  glm::mat4 view_proj{1.0f};
  glm::vec3 light_dir{0.0f, 0.0f, -1.0f};
  /// Draw parameters for this view on a white background.
  rtm::engine::DrawParams params() const {
    rtm::engine::DrawParams p;
    p.view_proj = view_proj;
    p.light_dir = light_dir;
    p.clear_color = {1.0f, 1.0f, 1.0f, 1.0f};
    return p;
  }
};
BoxView box_view(glm::vec3 lo, glm::vec3 hi, glm::vec3 dir);

inline glm::vec3 gv(const rtm::Vec3& p) { return {float(p.x), float(p.y), float(p.z)}; }

}  // namespace sample
