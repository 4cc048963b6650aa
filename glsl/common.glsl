// Layouts shared by every shader. Mirrored on the Rust side by
// render::PushConstants and render::FrameUniforms; a test checks both agree.

// The descriptor sets and their bindings, named once: src/render/bindings.rs
// holds the same numbers, and a test there checks this text against them.
#define FRAME_SET 0           // per frame
#define FRAME_UNIFORMS 0      // the Frame block
#define FRAME_NOISE 1         // noise_volume
#define FRAME_SHADOW_MAP 2    // shadow_map
#define FRAME_INSTANCES 3     // the batched draws' Instances
#define FRAME_JOINTS 4        // the skinned draws' Joints
#define FRAME_INFLUENCES 5    // the mesh registry's Influences
#define FRAME_SURFACES 6      // the mesh registry's Surfaces
#define FRAME_ENVIRONMENT 7   // environment: the sky's cube, prefiltered by roughness (ibl.glsl)
#define FRAME_IRRADIANCE 8    // irradiance_sh: the sky's irradiance, 9 SH coefficients (ibl.glsl)
#define FRAME_BRDF_LUT 9      // brdf_lut_map: the split sum's scale and bias of F0 (ibl.glsl)
#define TARGET_SET 1          // per target: what passes after the scene pass read (post.glsl)
#define TARGET_SCENE_DEPTH 0  // single-sample depth
#define TARGET_HDR 1          // the resolved HDR picture
#define TARGET_BLOOM 2        // the bloom chain's top level
#define TARGET_LOWERED 3      // a lowered frame's tone-mapped picture (upscale.frag)
#define TARGET_VOLUME 4       // the volumes drawn smaller (volume_upsample.frag)
#define TEXTURE_SET 2         // per draw: the mesh's textures (lambert.frag)
#define TEXTURE_BASE_COLOR 0
#define TEXTURE_NORMAL_MAP 1
#define TEXTURE_METAL_ROUGH 2   // pbr.frag: blue metalness, green roughness
#define TEXTURE_OCCLUSION 3     // pbr.frag: red
#define TEXTURE_EMISSIVE 4      // pbr.frag

// Per draw, 128 bytes (the guaranteed minimum of maxPushConstantsSize).
layout(push_constant) uniform Push {
    mat4 model;       // model -> world
    vec4 params[4];   // the shader's parameters, slots as in src/common/material.rs;
                      // slot 15 (params[3].w) is the editor's mark of the draw
} pc;

// Per frame.
layout(set = FRAME_SET, binding = FRAME_UNIFORMS) uniform Frame {
    mat4 view;
    mat4 proj;
    mat4 shadow;        // world -> the shadow map's clip space
    mat4 inv_view_proj; // clip space -> world
    vec4 camera_pos;    // xyz: eye in world space; w: the volume pass's divisor
                        // (volume_texel.glsl)
    vec4 light_pos;     // xyz: point light in world space; w: 1 when shadows are on
    vec4 light_color;   // rgb: colour times intensity (linear); a: 1 to dither the output
    vec4 sky_zenith;    // rgb: sky colour straight up
    vec4 sky_horizon;   // rgb: sky colour at the horizon (and the fog); w: 1 with a floor
    vec4 ground;        // rgb: colour below the horizon (hemisphere ambient from below,
                        // and the floor's); w: the floor's height
    vec4 fog;           // x, y: fog start and full distance from the eye; z: exposure; w: bloom
    vec4 time;          // x: shader time in seconds; y: 1 / shadow map size; zw: target size
    vec4 viewport;      // xy: where the scene is drawn in the target, zw: its size, in pixels
    vec4 output_rect;   // xy: where the view starts in the output, zw: its size (larger than
                        // viewport's when the viewport lowered its resolution)
    vec4 lowered;       // xy, zw: where the lowered picture the upscale reads lies in its
                        // image (the viewport's lowered rectangle, or the one kept from the
                        // last lowered frame while a still frame is drawn band by band)
} frame;

// Tileable 3D Perlin noise: r, g, b, a each twice the frequency and half the
// amplitude of the one before (spec §3.1). Sampled with REPEAT.
layout(set = FRAME_SET, binding = FRAME_NOISE) uniform sampler3D noise_volume;

// Depth from the point light (a spot shadow map aimed at the scene).
layout(set = FRAME_SET, binding = FRAME_SHADOW_MAP) uniform sampler2DShadow shadow_map;

// Per frame: the model matrices and parameters of batched draws, laid out
// as the push constants are (see instance.glsl).
struct Instance {
    mat4 model;
    vec4 params[4];
};
layout(std430, set = FRAME_SET, binding = FRAME_INSTANCES) readonly buffer Instances {
    Instance instances[];
};

// Per frame: the joint matrices of skinned draws (each takes a mesh's model
// space to the world; see instance.glsl).
layout(std430, set = FRAME_SET, binding = FRAME_JOINTS) readonly buffer Joints {
    mat4 joints[];
};

// The mesh registry's skinned vertices: four joints (indices into the
// draw's run of joints) and their weights each.
struct Influence {
    uvec4 joints;
    vec4 weights;
};
layout(std430, set = FRAME_SET, binding = FRAME_INFLUENCES) readonly buffer Influences {
    Influence influences[];
};

// The mesh registry's surface records, one per vertex at gl_VertexIndex:
// the tangent (xyz; w the bitangent's sign), texture coordinates, the normal
// map's scale, and the vertex colour (alpha -1: none); zeros and no colour
// for meshes without (src/render/mesh/pack.rs).
struct Surface {
    vec4 tangent;
    vec2 uv;
    float normal_scale;
    float unused;
    vec4 color;
};
layout(std430, set = FRAME_SET, binding = FRAME_SURFACES) readonly buffer Surfaces {
    Surface surfaces[];
};

// Per sky (src/render/environment): the sky as a cube seen from the middle
// of the scene, level 0 its radiance and each level after it prefiltered
// for a rougher GGX lobe; its irradiance over pi as nine spherical-harmonic
// coefficients (rgb; the order of sh.glsl); and the split sum's lookup
// table (red A, green B, by n.v across and roughness down). Read through
// ibl.glsl.
layout(set = FRAME_SET, binding = FRAME_ENVIRONMENT) uniform samplerCube environment;
layout(std430, set = FRAME_SET, binding = FRAME_IRRADIANCE) readonly buffer Irradiance {
    vec4 irradiance_sh[9];
};
layout(set = FRAME_SET, binding = FRAME_BRDF_LUT) uniform sampler2D brdf_lut_map;

// How much of the point light reaches point p with normal n: the shadow map
// with a 3x3 percentage-closer filter (each tap a 2x2 hardware compare). The
// lookup point is pushed off the surface along its normal, in proportion to
// the texel size and the grazing angle, which keeps acne away without the
// detachment of a large constant bias. 1 where shadows are off or p is
// outside the map.
float light_visibility_at(vec3 p, vec3 n) {
    if (frame.light_pos.w < 0.5) {
        return 1.0;
    }
    vec3 l = normalize(frame.light_pos.xyz - p);
    float texel = frame.time.y;
    float grazing = 1.0 - max(dot(n, l), 0.0);
    float dist = length(frame.light_pos.xyz - p);
    vec4 s = frame.shadow * vec4(p + n * dist * texel * (1.5 + 3.0 * grazing), 1.0);
    if (s.w <= 0.0) {
        return 1.0;
    }
    s.xyz /= s.w;
    vec2 uv = s.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || s.z > 1.0) {
        return 1.0;
    }
    // Four filtered lookups (each a 2x2 comparison) at the corners of a
    // square 2.25 texels wide: a soft edge about as wide as a 3x3 grid of
    // them 1.5 texels apart gave, at less than half its cost.
    float sum = 0.0;
    for (int y = 0; y < 2; y++) {
        for (int x = 0; x < 2; x++) {
            vec2 at = (vec2(x, y) * 2.0 - 1.0) * 1.125;
            sum += texture(shadow_map, vec3(uv + at * texel, s.z));
        }
    }
    return sum * 0.25;
}
