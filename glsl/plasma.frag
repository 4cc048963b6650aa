#version 450
// Electric plasma shell (extra credit): thin bright arcs along the zero
// crossings of two noise fields crawling in different directions, over a dark
// core, with a glowing rim where the surface turns away from the eye.
// params: color, speed, core, scale, thickness, rim
#include "shading.glsl"

void main() {
    vec3 color = COLOR_A;
    vec3 core = COLOR_B;
    float speed = SCALAR_0;
    float scale = SCALAR_1;
    float thickness = SCALAR_2;
    float rim = SCALAR_3;

    float t = shader_time() * speed;
    vec3 p = v_model * scale * 0.3;
    vec4 a = noise_aa(p + vec3(t * 0.11, -t * 0.07, t * 0.05));
    vec4 b = noise_aa(p.yzx * 1.3 + vec3(-t * 0.09, t * 0.06, t * 0.1));
    // distance to the zero crossing of each field, two octaves each
    float da = abs(a.r + a.g - 1.0);
    float db = abs(b.r + b.g - 1.0);
    float arcs = smoothstep(thickness, 0.0, da) + smoothstep(thickness, 0.0, db);
    float sparks = smoothstep(thickness * 0.5, 0.0, abs(a.b + b.a - 1.0)) * 0.6;
    float facing = max(dot(surface_normal(), to_eye()), 0.0);
    float fresnel = pow(1.0 - facing, 3.0) * rim;
    vec3 c = core + color * (arcs * 1.6 + sparks + fresnel) + vec3(1.0) * arcs * arcs * 0.3;
    emit(c);
}
