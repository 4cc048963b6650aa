// Fragment-shader helpers: inputs from mesh.vert, noise lookups, lighting.
#include "common.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_model;
layout(location = 3) in vec3 v_model_normal;

layout(location = 0) out vec4 out_color;

// Parameter slots (see src/material.rs): colour A, scalar, colour B, scalar, 8 scalars.
#define COLOR_A (pc.params[0].rgb)
#define SCALAR_0 (pc.params[0].a)
#define COLOR_B (pc.params[1].rgb)
#define SCALAR_1 (pc.params[1].a)
#define SCALAR_2 (pc.params[2].x)
#define SCALAR_3 (pc.params[2].y)
#define SCALAR_4 (pc.params[2].z)

float shader_time() { return frame.time.x; }

// The noise volume at a point; one unit of p spans the whole (tiling) volume.
vec4 noise(vec3 p) { return texture(noise_volume, p); }

// The four octaves of a sample summed, each channel already at half the
// amplitude of the one before: fractal noise around 0.5, about in [0, 1].
float fbm(vec4 n) { return n.r + n.g + n.b + n.a - 1.5; }

// Creased ("turbulence") sum: each octave folded at its mean so that it has a
// sharp crease where the noise crossed the fold.
float creased(vec4 n, float fold) {
    return abs(n.r - fold) + abs(n.g - 0.5) + abs(n.b - 0.5) + abs(n.a - 0.5);
}

// Surface normal facing the viewer (planes are drawn without culling).
vec3 surface_normal() {
    vec3 n = normalize(v_normal);
    return gl_FrontFacing ? n : -n;
}

vec3 to_light() { return normalize(frame.light_pos.xyz - v_world); }
vec3 to_eye() { return normalize(frame.camera_pos.xyz - v_world); }

// Diffuse lighting with a little ambient, for a surface colour.
vec3 diffuse(vec3 albedo) {
    float d = max(dot(surface_normal(), to_light()), 0.0);
    return albedo * (0.12 + 0.88 * d);
}

// The editor's mark on this draw (slot 15): 1 under the cursor, 2 selected,
// 3 an onion-skin ghost. 0 everywhere else, and in every render.
#define DRAW_MARK (pc.params[3].w)

// Writes the shaded colour, with the editor's mark: a rim tint for the node
// under the cursor and the selected one, a see-through tint for ghosts.
void emit(vec3 color) {
    float mark = DRAW_MARK;
    if (mark > 2.5) {
        // Every other pixel, like a screen door, so the scene shows through.
        if (((int(gl_FragCoord.x) ^ int(gl_FragCoord.y)) & 1) == 0) {
            discard;
        }
        color = mix(color, vec3(0.55, 0.75, 1.0), 0.6) * 0.8;
    } else if (mark > 0.5) {
        float rim = pow(1.0 - abs(dot(surface_normal(), to_eye())), 2.0);
        bool selected = mark > 1.5;
        vec3 tint = selected ? vec3(1.0, 0.55, 0.1) : vec3(1.0, 0.85, 0.5);
        color = mix(color, tint, selected ? 0.15 + 0.75 * rim : 0.06 + 0.4 * rim);
    }
    out_color = vec4(color, 1.0);
}

// Blinn-Phong highlight.
float highlight(float shininess) {
    vec3 n = surface_normal();
    vec3 l = to_light();
    vec3 h = normalize(l + to_eye());
    return dot(n, l) > 0.0 ? pow(max(dot(n, h), 0.0), shininess) : 0.0;
}
