#version 450
// The sky into level 0 of the environment cube, seen from the middle of
// the scene: the sky pass's gradient and ground (sky.glsl; not the light's
// glow, which the sky pass adds per pixel), and the
// endless floor where there is one, lit and fogged as the sky pass draws
// it but without shadows (the cube is drawn once per sky, not per frame
// of moving casters). The floor's lines are anti-aliased by the texel's
// footprint, found as fwidth would find it: from the next texels' rays.
#include "sky.glsl"
#include "cube.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

// Level 0's six faces.
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray cube_level;

// src/render/environment/look.rs: CubeLook.
layout(push_constant) uniform Look {
    vec4 zenith;      // rgb; w: the cube's size in texels
    vec4 horizon;     // rgb; w: 1 with a floor
    vec4 ground;      // rgb; w: the floor's height
    vec4 light_pos;   // xyz
    vec4 light_color; // rgb
    vec4 center;      // xyz: where the cube is seen from
    vec4 fog;         // xy: fog's start and full distance from the centre
} look;

// Where the ray from the centre along `dir` meets the floor, and how far
// along it; w < 0 where it does not.
vec4 floor_hit(vec3 dir) {
    vec3 c = look.center.xyz;
    float height = look.ground.w;
    if (dir.y >= 0.0 || c.y <= height) {
        return vec4(0.0, 0.0, 0.0, -1.0);
    }
    float t = (height - c.y) / dir.y;
    return vec4(c + dir * t, t);
}

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID);
    float size = look.zenith.w;
    if (id.x >= int(size) || id.y >= int(size)) {
        return;
    }
    SkyLook s = SkyLook(look.zenith.rgb, look.horizon.rgb, look.ground.rgb,
                        look.light_pos.xyz, look.light_color.rgb, look.fog.xy);
    vec3 dir = cube_dir(id.xy, id.z, size);
    vec3 color;
    if (dir.y >= 0.0) {
        color = sky_gradient(s, dir);
    } else {
        color = sky_below(s, dir.y);
        vec4 hit = floor_hit(dir);
        if (look.horizon.w > 0.5 && hit.w > 0.0) {
            // The next texels' rays, across and down the face.
            vec4 across = floor_hit(cube_dir(id.xy + ivec2(1, 0), id.z, size));
            vec4 down = floor_hit(cube_dir(id.xy + ivec2(0, 1), id.z, size));
            vec2 w = across.w > 0.0 && down.w > 0.0
                ? abs(across.xz - hit.xz) + abs(down.xz - hit.xz)
                : vec2(1e6);
            color = floor_color(s, hit.xyz, hit.w, w, 1.0);
        }
    }
    imageStore(cube_level, id, vec4(color, 1.0));
}
