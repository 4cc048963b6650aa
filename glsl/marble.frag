#version 450
// Flowing marble (our third shader): veins are the crests of a sine across the
// object, pushed around by turbulent noise that drifts over time, so the veins
// slowly flow; polished, with a Blinn-Phong highlight.
// @param base color 0.93 0.91 0.86 "stone colour"
// @param speed scalar 0 2 0.15 "how fast the veins flow"
// @param vein color 0.12 0.16 0.25 "vein colour"
// @param scale scalar 0.1 4 1 "vein spacing"
// @param turbulence scalar 0 8 3 "how much the veins wander"
// @param sharpness scalar 1 16 4 "how thin the veins are"
// @param seed
#include "shading.glsl"
#include "params"

void main() {
    vec3 base = P_base;
    vec3 vein = P_vein;
    float speed = P_speed;
    float scale = P_scale;
    float turbulence = P_turbulence;
    float sharpness = P_sharpness;

    float t = shader_time() * speed;
    vec3 p = v_model * scale;
    vec3 flow = vec3(t * 0.12, t * 0.05, -t * 0.04);
    // Smooth fractal noise bends the bands, a creased octave adds wiggles.
    vec4 n = noise_aa(p * 0.25 + flow);
    vec4 fine = noise_aa(p * 0.6 - flow);
    float warp = fbm(n) - 0.5 + 0.35 * (creased(fine, 0.5) - 0.25);
    float phase = (p.x + 0.5 * p.y + 0.25 * p.z) * 3.0 + turbulence * warp * 1.3;
    // Veins thinner than the pixels they cross would alias: where the phase
    // changes fast across a pixel, widen them and lower their contrast.
    float w = fwidth(phase);
    float soften = 1.0 / (1.0 + w * sharpness);
    float v = pow(1.0 - abs(sin(phase)), sharpness * 1.5 * soften) * soften;
    float v2 = pow(1.0 - abs(sin(phase * 2.7 + 1.3)), sharpness * 3.0 * soften) * 0.4 * soften * soften;
    vec3 albedo = mix(base, vein, clamp(v + v2, 0.0, 1.0));
    // a faint cloudiness in the stone itself
    albedo *= 0.92 + 0.16 * fbm(fine);
    emit(diffuse(albedo) + 0.35 * highlight(60.0));
}
