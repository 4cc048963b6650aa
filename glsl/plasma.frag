#version 450
// Electric plasma shell (extra credit): thin bright arcs along the zero
// crossings of two noise fields crawling in different directions, over a dark
// core, with a glowing rim where the surface turns away from the eye.
// @param color color 0.35 0.6 1.0 "arc colour"
// @param speed scalar 0 4 1 "how fast the arcs crawl"
// @param core color 0.05 0.0 0.15 "colour between arcs"
// @param scale scalar 0.1 4 1.5 "arc density"
// @param thickness scalar 0.005 0.3 0.06 "arc width"
// @param rim scalar 0 4 1.5 "strength of the rim glow"
// @param seed
#include "shading.glsl"
#include "params"

void main() {
    vec3 color = P_color;
    vec3 core = P_core;
    float speed = P_speed;
    float scale = P_scale;
    float thickness = P_thickness;
    float rim = P_rim;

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
