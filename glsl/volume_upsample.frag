#version 450
// The volumes (the flame), drawn at a fraction of the scene's resolution
// into their own image, added onto the HDR picture at the scene's size: a
// joint bilateral upsample by the scene's depth. Each pixel takes the four
// volume pixels around it, each weighed bilinearly and by how near the
// surface that volume pixel marched to (volume_texel.glsl) lies to this
// pixel's own, relative to its distance from the eye; so a flame behind a
// torch's rim does not spill onto the rim, nor the rim's dark pixels into
// the flame. Where none of the four is near (a thin sliver), the one
// nearest in depth alone. Drawn full-screen, added (the flame's blending).
#include "common.glsl"
#include "post.glsl"
#include "volume_texel.glsl"

layout(set = TARGET_SET, binding = TARGET_VOLUME) uniform sampler2D volume_color;

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

// A difference in distance of this fraction of the distance weighs half.
const float DEPTH_TOLERANCE = 0.03;

// The distance from the eye of the scene's surface at pixel p (far for the
// sky, where the depth is cleared to 1).
float distance_at(ivec2 p) {
    float depth = texelFetch(scene_depth, p, 0).r;
    if (depth >= 1.0) {
        return 1e6;
    }
    vec2 ndc = (vec2(p) + 0.5 - frame.viewport.xy) / frame.viewport.zw * 2.0 - 1.0;
    vec4 w = frame.inv_view_proj * vec4(ndc, depth, 1.0);
    return length(w.xyz / w.w - frame.camera_pos.xyz);
}

void main() {
    float d = float(volume_divisor());
    float here = distance_at(ivec2(gl_FragCoord.xy));
    // This pixel's centre among the volume pixels' centres.
    vec2 at = gl_FragCoord.xy / d - 0.5;
    ivec2 base = ivec2(floor(at));
    vec2 f = at - vec2(base);
    ivec2 first = ivec2(floor(frame.viewport.xy / d));
    ivec2 last = ivec2(ceil((frame.viewport.xy + frame.viewport.zw) / d)) - 1;
    vec3 sum = vec3(0.0);
    float total = 0.0;
    vec3 nearest = vec3(0.0);
    float nearest_gap = 1e30;
    for (int k = 0; k < 4; k++) {
        ivec2 o = ivec2(k & 1, k >> 1);
        ivec2 q = clamp(base + o, first, last);
        vec3 c = texelFetch(volume_color, q, 0).rgb;
        float gap = abs(distance_at(volume_texel(q)) - here) / (here * DEPTH_TOLERANCE);
        vec2 b = mix(1.0 - f, f, vec2(o));
        float w = b.x * b.y / (1.0 + gap * gap);
        sum += c * w;
        total += w;
        if (gap < nearest_gap) {
            nearest_gap = gap;
            nearest = c;
        }
    }
    vec3 light = total > 1e-3 ? sum / total : nearest;
    out_color = vec4(light, 1.0);
}
