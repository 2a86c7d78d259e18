// The two passes of the deferred frame in GLSL 4.50, the same maths as
// Tessera's (docs/shading-model.md):
//
//   G-buffer pass   every instance drawn once (one instanced draw per mesh
//                   and material) into three targets, 40 bytes per pixel
//                   as Tessera's GBuffer of an untextured frame: depth
//                   (reversed Z, float), position + view depth (RGBA32F),
//                   normal (its bits) + material index (RGBA32UI: a float
//                   target may flush an index's denormal bits to zero),
//                   visibility (R32UI)
//   lighting pass   a full-screen triangle reading the targets with
//                   texelFetch, the pixel's material from an SSBO of the
//                   materials' coefficients, every light of an SSBO, the
//                   Phong sum (seed ambient mode, Phong specular) into RGBA32F
#pragma once

namespace tessera::llvmpipe {

inline constexpr const char* kGBufferVertexShader = R"glsl(
#version 450 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
// One instance, as gpu_scene.h's GpuInstance (144 bytes).
struct Instance {
  mat4 object_to_world;
  mat4 normal_to_world;   // inverse transpose of the upper 3x3, in a mat4
  uvec4 primitive_base;   // x: the instance's first triangle in the frame
};
layout(std430, binding = 1) readonly buffer Instances { Instance instances[]; };
uniform int u_instance_base;  // the batch's first instance
uniform mat4 u_world_to_clip;  // reversed Z (<tessera/frame_camera.h>)
out vec3 v_world;
out vec3 v_normal;
flat out uint v_primitive_base;
void main() {
  Instance inst = instances[u_instance_base + gl_InstanceID];
  vec4 world = inst.object_to_world * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(inst.normal_to_world) * a_normal;
  v_primitive_base = inst.primitive_base.x;
  gl_Position = u_world_to_clip * world;
}
)glsl";

inline constexpr const char* kGBufferFragmentShader = R"glsl(
#version 450 core
in vec3 v_world;
in vec3 v_normal;
flat in uint v_primitive_base;
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform uint u_material;
layout(location = 0) out vec4 o_position_view_depth;
layout(location = 1) out uvec4 o_normal_material;
layout(location = 2) out uint o_visibility;
void main() {
  // The interpolated normal, renormalized; the face normal where opposite
  // vertex normals cancel (cross of the screen derivatives points at the
  // viewer, so it is the front side's normal on a front face).
  float len = length(v_normal);
  vec3 n;
  if (len > 1e-20) {
    n = v_normal / len;
  } else {
    vec3 c = normalize(cross(dFdx(v_world), dFdy(v_world)));
    n = gl_FrontFacing ? c : -c;
  }
  uint visibility = v_primitive_base + uint(gl_PrimitiveID);  // gl_PrimitiveID restarts per instance
  if (!gl_FrontFacing) {  // a drawn back face is double-sided: lit from the viewer's side
    n = -n;
    visibility |= 0x80000000u;
  }
  o_position_view_depth = vec4(v_world, dot(v_world - u_eye, u_forward));
  o_normal_material = uvec4(floatBitsToUint(n), u_material);
  o_visibility = visibility;
}
)glsl";

// No vertex buffer: gl_VertexID 0, 1, 2 give a triangle that covers the screen.
inline constexpr const char* kFullScreenVertexShader = R"glsl(
#version 450 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)glsl";

inline constexpr const char* kLightingFragmentShader = R"glsl(
#version 450 core
// One light, six vec4 (96 bytes), as gpu_lights.h packs it.
struct Light {
  vec4 position_type;      // q; type 0 distant, 1 point, 2 spot
  vec4 direction_range;    // s (unit, the way the light travels); R, < 0 without a range
  vec4 ambient_radius;     // La (gl ambient mode only); influence radius r_inf
  vec4 diffuse_cos_inner;  // Ld; cos(theta_i)
  vec4 specular_cos_outer; // Ls; cos(theta_o)
  vec4 attenuation_exponent;  // (a, b, c); spot exponent e
};
layout(std430, binding = 0) readonly buffer Lights { Light lights[]; };
// One material, four vec4 (64 bytes), as gpu_scene.h's GpuMaterial.
struct Material {
  vec4 ka_ke_r, kd_ke_g, ks_ke_b;
  vec4 shininess;  // x
};
layout(std430, binding = 2) readonly buffer Materials { Material materials[]; };
layout(binding = 0) uniform sampler2D t_position_view_depth;
layout(binding = 1) uniform usampler2D t_normal_material;
layout(binding = 2) uniform usampler2D t_visibility;
uniform vec3 u_ambient;  // La_scene + ambient lights + every light's La (seed mode)
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform bool u_orthographic;
uniform int u_light_count;
layout(location = 0) out vec4 o_colour;

// x^y with 0^0 = 1 and 0^y = 0 (GLSL leaves pow(0, y <= 0) undefined).
float power(float x, float y) {
  if (y == 0.0) return 1.0;
  return x > 0.0 ? pow(x, y) : 0.0;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  if (texelFetch(t_visibility, pixel, 0).r == 0xFFFFFFFFu) {
    o_colour = vec4(0.0);
    return;
  }
  vec4 pv = texelFetch(t_position_view_depth, pixel, 0);
  uvec4 nm = texelFetch(t_normal_material, pixel, 0);
  Material m = materials[nm.w];
  vec4 a = m.ka_ke_r, d = m.kd_ke_g, s = m.ks_ke_b;
  vec3 p = pv.xyz, n = uintBitsToFloat(nm.xyz);
  float alpha = m.shininess.x;
  vec3 ka = a.xyz, kd = d.xyz, ks = s.xyz, ke = vec3(a.w, d.w, s.w);
  vec3 v = u_orthographic ? -u_forward : normalize(u_eye - p);

  vec3 colour = ke + ka * u_ambient;
  for (int i = 0; i < u_light_count; ++i) {
    Light light = lights[i];
    int type = int(light.position_type.w);
    vec3 l;
    float factor = 1.0;  // f_att * spot
    if (type == 0) {
      l = -light.direction_range.xyz;
    } else {
      vec3 to_light = light.position_type.xyz - p;
      float dist = length(to_light);
      if (!(dist < light.ambient_radius.w)) continue;  // outside the influence radius
      l = to_light / dist;
      vec3 abc = light.attenuation_exponent.xyz;
      factor = 1.0 / (abc.x + abc.y * dist + abc.z * dist * dist);
      float range = light.direction_range.w;
      if (range >= 0.0) {
        float q = dist / range;
        float w = clamp(1.0 - q * q * q * q, 0.0, 1.0);
        factor *= w * w;
      }
      if (type == 2) {
        float cos_t = dot(-l, light.direction_range.xyz);
        float cos_inner = light.diffuse_cos_inner.w, cos_outer = light.specular_cos_outer.w;
        float cone;
        if (cos_inner > cos_outer) {  // theta_i < theta_o: the soft edge
          float t = clamp((cos_t - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
          cone = t * t;
        } else {
          cone = cos_t >= cos_outer ? 1.0 : 0.0;
        }
        factor *= cone * power(max(cos_t, 0.0), light.attenuation_exponent.w);
      }
    }
    float ndotl = dot(l, n);
    float diffuse = max(ndotl, 0.0);
    float specular = 0.0;
    if (ndotl > 0.0) {
      vec3 r = 2.0 * ndotl * n - l;
      specular = power(max(dot(r, v), 0.0), alpha);
    }
    colour += factor * (kd * light.diffuse_cos_inner.xyz * diffuse +
                        ks * light.specular_cos_outer.xyz * specular);
  }
  o_colour = vec4(colour, 1.0);
}
)glsl";

}  // namespace tessera::llvmpipe
