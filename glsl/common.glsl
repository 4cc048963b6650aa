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
    vec4 camera_pos;  // xyz: eye in world space
    vec4 light_pos;   // xyz: point light in world space
    vec4 time;        // x: shader time in seconds (frame / fps, or the wall clock in the window)
} frame;

// Tileable 3D Perlin noise: r, g, b, a each twice the frequency and half the
// amplitude of the one before (spec §3.1). Sampled with REPEAT.
layout(set = 0, binding = 1) uniform sampler3D noise_volume;
