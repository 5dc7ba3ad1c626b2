// engine/render/materials.h — the materials of a loaded glTF scene
// (rtm::SceneGraph) as engine Materials: base-color factor, and the
// base-color texture decoded (PNG or JPEG) with its sampler. An image this
// renderer cannot decode (KTX2, WebP, a broken file) is reported once
// through `warn`, and every material using it shows its factor alone.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/render/material.h"
#include "engine/render/renderer.h"
#include "rt_mesh/asset/scene.h"
#include "rt_mesh/core/result.h"

namespace rtm::engine {

/// One Material per graph.materials entry (same order). `file` starts the
/// warnings ("lamp.gltf: images[2] (x.ktx2): not a PNG or JPEG image ...").
/// Errors only from the device (out of memory, ...). Precondition: no Device
/// frame is open (each texture uploads in a frame of its own).
Result<std::vector<std::unique_ptr<Material>>> create_scene_materials(
    Renderer& renderer, const SceneGraph& graph, const std::string& file,
    const std::function<void(const std::string&)>& warn);

}  // namespace rtm::engine
