// The mesh's surface for the lit shaders (lambert.frag, pbr.frag): its
// textures (set 2, one set per mesh), where the fragment is in them, its
// vertex colour, and the shading normal its normal map bends.
#include "shading.glsl"

layout(location = 14) in vec2 v_uv;
layout(location = 4) in vec4 v_tangent;
layout(location = 5) in float v_normal_scale;
// The vertex colour (glTF's COLOR_0, linear RGBA); see vertex_color().
layout(location = 6) in vec4 v_color;
layout(set = TEXTURE_SET, binding = TEXTURE_BASE_COLOR) uniform sampler2D base_color;
layout(set = TEXTURE_SET, binding = TEXTURE_NORMAL_MAP) uniform sampler2D normal_map;

// The vertex colour, exactly white for meshes without one: their surface
// records hold an alpha of -1, which no colour has (src/render/mesh/pack.rs).
vec4 vertex_color() {
    return v_color.a < -0.5 ? vec4(1.0) : v_color;
}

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
