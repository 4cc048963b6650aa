// Layouts shared by every shader. Mirrored on the Rust side by
// render::PushConstants and render::FrameUniforms; a test checks both agree.

// Per draw, 128 bytes (the guaranteed minimum of maxPushConstantsSize).
layout(push_constant) uniform Push {
    mat4 model;       // model -> world
    vec4 params[4];   // the shader's parameters, slots as in src/material.rs;
                      // slot 15 (params[3].w) is the editor's mark of the draw
} pc;

// Per frame.
layout(set = 0, binding = 0) uniform Frame {
    mat4 view;
    mat4 proj;
    mat4 shadow;        // world -> the shadow map's clip space
    mat4 inv_view_proj; // clip space -> world
    vec4 camera_pos;    // xyz: eye in world space
    vec4 light_pos;     // xyz: point light in world space; w: 1 when shadows are on
    vec4 light_color;   // rgb: colour times intensity (linear); a: 1 to dither the output
    vec4 sky_zenith;    // rgb: sky colour straight up
    vec4 sky_horizon;   // rgb: sky colour at the horizon (and the fog)
    vec4 ground;        // rgb: colour below the horizon (hemisphere ambient from below)
    vec4 fog;           // x, y: fog start and full distance from the eye; z: exposure; w: bloom
    vec4 time;          // x: shader time in seconds; y: 1 / shadow map size; zw: target size
    vec4 viewport;      // xy: where the view starts in the target, zw: its size, in pixels
} frame;

// Tileable 3D Perlin noise: r, g, b, a each twice the frequency and half the
// amplitude of the one before (spec §3.1). Sampled with REPEAT.
layout(set = 0, binding = 1) uniform sampler3D noise_volume;

// Depth from the point light (a spot shadow map aimed at the scene).
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
