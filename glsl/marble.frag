#version 450
// Flowing marble (our third shader): veins are the crests of a sine across the
// object, pushed around by turbulent noise that drifts over time, so the veins
// slowly flow; polished, with a Blinn-Phong highlight.
// params: base, speed, vein, scale, turbulence, sharpness
#include "shading.glsl"

void main() {
    vec3 base = COLOR_A;
    vec3 vein = COLOR_B;
    float speed = SCALAR_0;
    float scale = SCALAR_1;
    float turbulence = SCALAR_2;
    float sharpness = SCALAR_3;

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
