#version 450
// RT mesh vertex shader: positions morph between the source (t = 0) and the
// glTF morph target (t = 1) on the GPU; connectivity comes from the index buffer
// the rebuild thread published for the same t.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_target;
layout(location = 2) in vec3 in_normal;
layout(location = 3) in vec3 in_target_normal;
layout(location = 4) in uint in_chart;

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 light_dir_t;   // xyz light direction, w morph t
  vec4 params;        // x: 1 = chart colors, y: 1 = wireframe overlay (mesh.frag)
  vec4 back_color;    // a > 0.5: back faces in flat rgb (mesh.frag)
} pc;

layout(location = 0) out vec3 v_normal;
layout(location = 1) flat out uint v_chart;

void main() {
  float t = pc.light_dir_t.w;
  vec3 p = mix(in_position, in_target, t);
  v_normal = normalize(mix(in_normal, in_target_normal, t));
  v_chart = in_chart;
  gl_Position = pc.view_proj * vec4(p, 1.0);
}
