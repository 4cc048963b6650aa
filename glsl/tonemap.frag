#version 450
// HDR to the display: exposure, bloom added, then Khronos PBR Neutral tone
// mapping into the sRGB target (the hardware encodes sRGB). PBR Neutral
// (Khronos, "PBR Neutral Tone Mapping", 2024) keeps colours below about 0.8
// as they are, so an artist's colours come out as picked, and rolls bright
// values off toward white without the hue shifts of ACES: fire and lava stay
// orange and their hottest parts turn white-hot. A tiny ordered dither hides
// banding in the sky's gradients; it depends only on the pixel, so frames
// stay byte-for-byte reproducible.
#include "common.glsl"
#include "post.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

vec3 pbr_neutral(vec3 color) {
    const float start = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(color.r, min(color.g, color.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    color -= offset;
    float peak = max(color.r, max(color.g, color.b));
    if (peak < start) {
        return color;
    }
    float d = 1.0 - start;
    float new_peak = 1.0 - d * d / (peak + d - start);
    color *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(color, vec3(new_peak), g);
}

vec3 to_srgb(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

vec3 from_srgb(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec3 hdr = texelFetch(hdr_color, px, 0).rgb;
    vec2 uv = (vec2(px) + 0.5) / frame.time.zw;
    hdr += textureLod(bloom_color, uv, 0.0).rgb * frame.fog.w;
    vec3 color = pbr_neutral(max(hdr * frame.fog.z, vec3(0.0)));
    // A 4x4 Bayer dither of half an 8-bit step, added in sRGB terms (the
    // target encodes what we write as linear).
    // The matrix's entry from the bits of x ^ y and y, interleaved:
    // 0 8 2 10 / 12 4 14 6 / 3 11 1 9 / 15 7 13 5 (no table to index).
    int v = (px.x ^ px.y) & 3;
    int y = px.y & 3;
    int bayer = ((v & 1) << 3) | ((y & 1) << 2) | (v & 2) | (y >> 1);
    float dither = frame.light_color.a * (float(bayer) / 16.0 - 0.5) / 255.0;
    color = from_srgb(clamp(to_srgb(clamp(color, 0.0, 1.0)) + dither, 0.0, 1.0));
    out_color = vec4(color, 1.0);
}
