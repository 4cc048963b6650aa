// Fragment-shader helpers: inputs from mesh.vert, noise lookups, lighting,
// and emit(), which every material shader ends with.
#include "common.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_model;
layout(location = 3) in vec3 v_model_normal;
// The draw's parameters: its push constants, or its instance's in a batch
// (written by the vertex shader; the generated P_ names read them).
layout(location = 10) flat in vec4 v_params[4];
#define DRAW_PARAMS v_params

layout(location = 0) out vec4 out_color;

// Each material shader declares its parameters (`// @param` lines) and
// reads them as P_<name> after `#include "params"` (src/common/shader_source.rs).

// The object's noise seed (slot 12): the `seed` parameter, or when that is
// 0 a hash of the node's name (filled in per draw, see src/framer.rs).
#define DRAW_SEED (DRAW_PARAMS[3].x)

float shader_time() { return frame.time.x; }

// Where this object's noise starts: a per-object offset into the tiling
// volume, so two objects with the same parameters look different.
vec3 seed_offset() {
    float s = DRAW_SEED;
    return fract(vec3(s * 0.1031, s * 0.1133, s * 0.0973) + vec3(0.31, 0.57, 0.83));
}

// The noise volume at a point; one unit of p spans the whole (tiling) volume.
vec4 noise(vec3 p) { return texture(noise_volume, p + seed_offset()); }

// How much of each octave to keep where it is finer than the pixels: an
// octave whose period covers less than about two pixels fades to its mean,
// so small or distant objects do not speckle. `p` is the lookup point, 128
// texels per unit, the red octave 4 cells per unit and each next one twice.
vec4 octave_weights(vec3 p) {
    float cells_per_pixel = length(fwidth(p)) * 4.0;
    vec4 per_pixel = cells_per_pixel * vec4(1.0, 2.0, 4.0, 8.0);
    return clamp(2.0 - 2.0 * per_pixel, 0.0, 1.0);
}

// noise() with its too-fine octaves faded to their mean.
vec4 noise_aa(vec3 p) {
    return 0.5 + (noise(p) - 0.5) * octave_weights(p);
}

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

// How much of the point light reaches this fragment (see light_visibility_at).
float light_visibility() {
    return light_visibility_at(v_world, surface_normal());
}

// Hemisphere ambient: the sky's colour from above, the ground's from below.
vec3 ambient(vec3 n) {
    float up = n.y * 0.5 + 0.5;
    vec3 sky = mix(frame.sky_horizon.rgb, frame.sky_zenith.rgb, 0.5);
    return mix(frame.ground.rgb, sky, up) * 0.45;
}

// Lit surface colour with shading normal n (facing the viewer): hemisphere
// ambient plus the point light, shadowed (the shadow looks up along the
// geometric normal).
vec3 diffuse_at(vec3 albedo, vec3 n) {
    float d = max(dot(n, to_light()), 0.0);
    return albedo * (ambient(n) + frame.light_color.rgb * d * light_visibility());
}

vec3 diffuse(vec3 albedo) { return diffuse_at(albedo, surface_normal()); }

// Blinn-Phong highlight with shading normal n, in the light's colour,
// shadowed.
vec3 highlight_at(float shininess, vec3 n) {
    vec3 l = to_light();
    vec3 h = normalize(l + to_eye());
    float s = dot(n, l) > 0.0 ? pow(max(dot(n, h), 0.0), shininess) : 0.0;
    return frame.light_color.rgb * s * light_visibility();
}

vec3 highlight(float shininess) { return highlight_at(shininess, surface_normal()); }

// Distance fog toward the horizon colour: far surfaces (the edges of the
// floor) melt into the sky instead of ending in a hard line.
vec3 fogged(vec3 color) {
    float d = length(frame.camera_pos.xyz - v_world);
    float f = smoothstep(frame.fog.x, frame.fog.y, d);
    return mix(color, frame.sky_horizon.rgb, f);
}

// The editor's mark on this draw (slot 15): 1 under the cursor, 2 selected,
// 3 an onion-skin ghost. 0 everywhere else, and in every render.
#define DRAW_MARK (DRAW_PARAMS[3].w)

// Writes the shaded colour (linear radiance; emissive shaders go above 1)
// with its alpha (what a blending or alpha-to-coverage pipeline reads; 1
// otherwise), fogged, with the editor's mark: a rim tint for the node
// under the cursor and the selected one, a see-through tint for ghosts.
void emit_with_alpha(vec3 color, float alpha) {
    color = fogged(color);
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
    out_color = vec4(color, alpha);
}

// emit_with_alpha, opaque.
void emit(vec3 color) {
    emit_with_alpha(color, 1.0);
}
