#version 450
// Bloom for emissive shaders, on the HDR picture: a chain of half-size
// copies, then back up, each level adding the blurred one below (the "dual
// filter" of M. Bjørge, "Bandwidth-Efficient Rendering", SIGGRAPH 2015:
// 5 taps down, 8 taps up). The first step goes straight to a quarter of the
// picture's size: four bilinear taps, each the mean of a 2x2 block, average
// the 4x4 texels under the pixel (a quarter of the work of a half-size first
// level, whose detail the blur loses anyway), and keeps only what is brighter
// than 1 (emission), with a soft knee.
layout(local_size_x = 8, local_size_y = 8) in;

layout(set = 0, binding = 0) uniform sampler2D src;
layout(set = 0, binding = 1, rgba16f) uniform image2D dst;

layout(push_constant) uniform Bloom {
    vec2 src_texel;  // 1 / the source level's size
    int mode;        // 0: first step down (threshold), 1: down, 2: up (add)
    float threshold;
} pc;

vec3 bright(vec3 c) {
    float peak = max(c.r, max(c.g, c.b));
    float knee = 0.5;
    float soft = clamp(peak - pc.threshold + knee, 0.0, 2.0 * knee);
    soft = soft * soft / (4.0 * knee + 1e-4);
    float keep = max(soft, peak - pc.threshold) / max(peak, 1e-4);
    return c * keep;
}

void main() {
    ivec2 size = imageSize(dst);
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= size.x || px.y >= size.y) {
        return;
    }
    vec2 uv = (vec2(px) + 0.5) / vec2(size);
    vec2 h = pc.src_texel;
    vec3 c;
    if (pc.mode == 0) {
        c = textureLod(src, uv + vec2(-h.x, -h.y), 0.0).rgb;
        c += textureLod(src, uv + vec2(h.x, -h.y), 0.0).rgb;
        c += textureLod(src, uv + vec2(-h.x, h.y), 0.0).rgb;
        c += textureLod(src, uv + vec2(h.x, h.y), 0.0).rgb;
        c = bright(c * 0.25);
    } else if (pc.mode == 1) {
        c = textureLod(src, uv, 0.0).rgb * 4.0;
        c += textureLod(src, uv - h, 0.0).rgb;
        c += textureLod(src, uv + h, 0.0).rgb;
        c += textureLod(src, uv + vec2(h.x, -h.y), 0.0).rgb;
        c += textureLod(src, uv - vec2(h.x, -h.y), 0.0).rgb;
        c /= 8.0;
    } else {
        vec3 s = textureLod(src, uv + vec2(-2.0 * h.x, 0.0), 0.0).rgb;
        s += textureLod(src, uv + vec2(-h.x, h.y), 0.0).rgb * 2.0;
        s += textureLod(src, uv + vec2(0.0, 2.0 * h.y), 0.0).rgb;
        s += textureLod(src, uv + vec2(h.x, h.y), 0.0).rgb * 2.0;
        s += textureLod(src, uv + vec2(2.0 * h.x, 0.0), 0.0).rgb;
        s += textureLod(src, uv + vec2(h.x, -h.y), 0.0).rgb * 2.0;
        s += textureLod(src, uv + vec2(0.0, -2.0 * h.y), 0.0).rgb;
        s += textureLod(src, uv + vec2(-h.x, -h.y), 0.0).rgb * 2.0;
        c = imageLoad(dst, px).rgb + s / 12.0;
    }
    imageStore(dst, px, vec4(c, 1.0));
}
