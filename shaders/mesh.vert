#version 450
// RT mesh vertex shader: positions morph between the source (t = 0) and the
// glTF morph target (t = 1) on the GPU; connectivity comes from the index buffer
// the rebuild thread published for the same t. The model matrix is folded into
// mvp and the normal matrix (engine/render/pipeline.h MeshPushConstants).
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_target;
layout(location = 2) in vec3 in_normal;
layout(location = 3) in vec3 in_target_normal;
layout(location = 4) in uint in_chart;
layout(location = 5) in vec2 in_uv;
layout(location = 6) in vec4 in_color;
layout(location = 7) in vec3 in_path0;  // a morph's path offsets at its keys (zero without one)
layout(location = 8) in vec3 in_path1;
layout(location = 9) in vec3 in_path2;

layout(push_constant) uniform Push {
  mat4 mvp;
  vec4 normal0;  // w: morph t
  vec4 normal1;  // w: base-color factor (unorm4x8 bits)
  vec4 normal2;  // w: back-face colour (unorm4x8 bits)
  vec4 light;    // xyz: light direction (world), w: flags (bits; 8..9: the morph's path keys)
} pc;

layout(location = 0) out vec3 v_normal;
layout(location = 1) flat out uint v_chart;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out vec4 v_color;
layout(location = 4) out vec3 v_model;  // model-space position (flat normals from its derivatives)

void main() {
  float t = pc.normal0.w;
  vec3 p = mix(in_position, in_target, t);
  // The morph path: key k (0-based) at t = (k + 1) / (keys + 1), hats between
  // (rtm::morph_path_weight); offsets beyond the asset's keys are zero.
  uint keys = (floatBitsToUint(pc.light.w) >> 8) & 3u;
  if (keys > 0u) {
    float s = t * float(keys + 1u);
    p += max(0.0, 1.0 - abs(s - 1.0)) * in_path0 + max(0.0, 1.0 - abs(s - 2.0)) * in_path1 +
         max(0.0, 1.0 - abs(s - 3.0)) * in_path2;
  }
  mat3 nm = mat3(pc.normal0.xyz, pc.normal1.xyz, pc.normal2.xyz);
  v_normal = nm * normalize(mix(in_normal, in_target_normal, t));
  v_chart = in_chart;
  v_uv = in_uv;
  v_color = in_color;
  v_model = p;
  gl_Position = pc.mvp * vec4(p, 1.0);
}
