// rt_mesh/runtime/selection.h — what the connectivity is built for
// (docs/DESIGN.md "select"): a small value type the renderer posts and the
// rebuild consumes. Copy it, compare it; any thread.
#pragma once

#include "rt_mesh/core/math.h"

namespace rtm {

struct Selection {
  float level = 1.0f;    ///< LOD level in [0, 1]; 1 = full detail (kept_vertices); morph assets ignore it
  float morph_t = 0.0f;  ///< morph parameter in [0, 1]; the shown positions use this t
  /// View-dependent LOD by screen-space error (kept_for_view, runtime/kept.h),
  /// on when pixel_error > 0 and the asset stores removal errors (lod_error;
  /// otherwise `level` decides): a vertex is kept while the geometric error
  /// at which the bake removed it, projected at its distance from `eye`,
  /// exceeds pixel_error pixels. `eye` is in the primitive's own (model)
  /// coordinates: the camera position through the inverse model matrix —
  /// for a uniform scale the model's scale cancels out.
  float pixel_error = 0.0f;
  Vec3 eye{};
  float fov_y = 1.0471976f;         ///< vertical field of view, radians (60 degrees)
  float viewport_height = 1080.0f;  ///< pixels
  friend bool operator==(const Selection&, const Selection&) = default;
};

}  // namespace rtm
