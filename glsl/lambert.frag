#version 450
// Default lit shader: Blinn-Phong with the mesh's colour, times its
// base-colour texture (a white texel for meshes without one, which changes
// nothing), its normals bent by its normal map where it has one (glTF's
// normalTexture: tangent space, x and y scaled; a flat texel and no
// tangent for meshes without, which changes nothing).
// @param color color 0.8 0.8 0.8 "diffuse colour"
// @param shininess scalar 1 256 32 "Blinn-Phong exponent"
// @param specular scalar 0 1 0.3 "specular strength"
#include "shading.glsl"
#include "params"

layout(location = 14) in vec2 v_uv;
layout(location = 4) in vec4 v_tangent;
layout(location = 5) in float v_normal_scale;
layout(set = 2, binding = 0) uniform sampler2D base_color;
layout(set = 2, binding = 1) uniform sampler2D normal_map;

// The shading normal: the surface's, or where the mesh has a normal map
// and a tangent, the map's normal in the tangent frame (glTF 2.0 §3.9.3:
// bitangent = w * normal x tangent).
// Seen from behind, the whole frame turns over (t, b and n negated), as
// glTF's sample viewer does it.
vec3 shading_normal() {
    if (v_normal_scale == 0.0 || dot(v_tangent.xyz, v_tangent.xyz) < 1e-12) {
        return surface_normal();
    }
    vec3 n = normalize(v_normal);
    vec3 t = normalize(v_tangent.xyz - n * dot(n, v_tangent.xyz));
    vec3 b = cross(n, t) * v_tangent.w;
    vec3 m = texture(normal_map, v_uv).xyz * 2.0 - 1.0;
    m.xy *= v_normal_scale;
    vec3 bent = normalize(t * m.x + b * m.y + n * m.z);
    return gl_FrontFacing ? bent : -bent;
}

void main() {
    vec3 albedo = P_color * texture(base_color, v_uv).rgb;
    vec3 n = shading_normal();
    float shininess = P_shininess;
    float specular = P_specular;
    emit(diffuse_at(albedo, n) + specular * highlight_at(shininess, n));
}
