#version 450
// Volumetric flame (beyond the spec): the view ray is marched through the
// node's [-1, 1]^3 box in model space. At each step, noise (recursively
// distorted, as fire.frag's, rising and evolving) decides how much flame
// there is inside a teardrop that narrows toward the top; hot parts glow
// from FireColor2 through FireColor1 to white. The light is added on top of
// the scene (additive blending, no depth write), so the flame reaches past
// any solid it starts from, and the march stops at the scene's depth, so it
// never shows through what stands in front of it. The box's back faces are
// drawn (front faces culled), so the camera may be inside. Cost: the pixels
// the box covers times `steps`; with HDR it is drawn at half or a quarter of
// the scene's resolution (volume_texel.glsl) and scaled up by the scene's
// depth (volume_upsample.frag).
// @param color1 color 1.0 0.75 0.3 "the hot core"
// @param speed scalar 0 4 1 "how fast the flame rises and flickers"
// @param color2 color 0.9 0.18 0.02 "the cooler edge"
// @param scale scalar 0.1 4 1 "noise frequency in model space"
// @param turbulence scalar 0 2 0.5 "how much the flame is torn"
// @param intensity scalar 0.1 16 3 "brightness (emission)"
// @param steps scalar 4 96 24 "ray-march steps per pixel (cost)"
// @param world_up toggle on "the flame rises toward the world's up, not the model's +y"
// @param seed
#include "shading.glsl"
#include "params"
#include "post.glsl"
#include "volume_texel.glsl"

layout(location = 4) flat in vec3 v_eye_model;
layout(location = 5) flat in vec3 v_up_model;
layout(location = 6) flat in mat4 v_to_model;

// Where the ray o + t d is inside [-1, 1]^3.
vec2 box(vec3 o, vec3 d) {
    vec3 inv = 1.0 / d;
    vec3 a = (-1.0 - o) * inv;
    vec3 b = (1.0 - o) * inv;
    vec3 lo = min(a, b);
    vec3 hi = max(a, b);
    return vec2(max(max(lo.x, lo.y), lo.z), min(min(hi.x, hi.y), hi.z));
}

// 0..1 per pixel, to start each ray at a different point of its first step
// (hides the step pattern); fixed per pixel, so frames reproduce exactly.
float pixel_hash(ivec2 p) {
    uint h = uint(p.x) * 1664525u + uint(p.y) * 1013904223u;
    h ^= h >> 16; h *= 2246822519u; h ^= h >> 13;
    return float(h & 0xffffu) / 65536.0;
}

void main() {
    vec3 color1 = P_color1;
    vec3 color2 = P_color2;
    float speed = P_speed;
    float scale = P_scale;
    float turbulence = P_turbulence;
    float intensity = P_intensity;
    int steps = int(P_steps);
    bool world_up = P_world_up;

    vec3 ro = v_eye_model;
    vec3 rd = normalize(v_model - ro);
    vec2 span = box(ro, rd);
    float t_in = max(span.x, 0.0);
    float t_out = span.y;
    // The scene's surface behind this pixel, in the same model-space units.
    ivec2 px = ivec2(gl_FragCoord.xy);
    ivec2 at = volume_texel(px);
    float depth = texelFetch(scene_depth, at, 0).r;
    if (depth < 1.0) {
        vec2 ndc = (vec2(at) + 0.5 - frame.viewport.xy) / frame.viewport.zw * 2.0 - 1.0;
        vec4 w = frame.inv_view_proj * vec4(ndc, depth, 1.0);
        vec3 hit = (v_to_model * vec4(w.xyz / w.w, 1.0)).xyz;
        t_out = min(t_out, length(hit - ro));
    }
    if (t_out <= t_in) {
        discard;
    }
    vec3 up = world_up ? v_up_model : vec3(0.0, 1.0, 0.0);
    // Along the model's +y the flame fills the box from its floor. Rising
    // toward the world's up it starts just below the box's centre, so a box
    // centred on a torch's mouth keeps the flame on it however the torch
    // tilts (the box's bottom half may point anywhere).
    float base = world_up ? -0.25 : -1.0;
    float t = shader_time() * speed;
    // Two lookups drifting at different rates, blended back and forth, so
    // tongues form, rise and die instead of scrolling by as one piece.
    float phase = fract(t * 0.35);
    float blend = abs(phase * 2.0 - 1.0);
    float dt = (t_out - t_in) / float(steps);
    float s = t_in + dt * pixel_hash(px);
    vec3 light = vec3(0.0);
    float transmit = 1.0;
    for (int i = 0; i < steps; i++, s += dt) {
        vec3 p = ro + rd * s;
        float h = dot(p, up);
        float height = clamp((h - base) / (1.0 - base), 0.0, 1.0);
        vec3 across = p - up * h;
        // A teardrop: widest a third of the way up, to a point at the top.
        float width = (1.0 - base) * 0.4 * pow(1.0 - height, 0.65)
            * (0.55 + 0.45 * smoothstep(0.0, 0.35, height));
        vec3 q = (across + up * (h * 0.55 - t)) * scale * 0.45;
        vec4 warp = noise(q * 0.6 + up * t * 0.2);
        vec3 bend = (warp.rgb - 0.5) * turbulence;
        vec4 n1 = noise(q + bend);
        vec4 n2 = noise(q * 1.07 + bend + vec3(0.37, 0.11, 0.73) - up * phase * 0.3);
        float n = mix(fbm(n1), fbm(n2), blend);
        float edge = length(across) / max(width, 1e-3) + (n - 0.5) * turbulence * 1.4;
        float density = smoothstep(1.0, 0.35, edge)
            * smoothstep(0.0, 0.1, height) * (1.0 - smoothstep(0.8, 1.0, height));
        if (density <= 0.001) {
            continue;
        }
        float heat = density * (1.1 - 0.8 * height) * (0.75 + 0.5 * n);
        vec3 c = color2 * smoothstep(0.0, 0.45, heat);
        c = mix(c, color1, smoothstep(0.35, 0.85, heat));
        c += vec3(1.0, 0.95, 0.85) * smoothstep(0.8, 1.2, heat) * 0.8;
        light += transmit * c * density * dt;
        transmit *= exp(-density * 0.9 * dt);
    }
    out_color = vec4(light * intensity, 1.0);
}
