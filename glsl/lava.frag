#version 450
// Molten lava under a cooling crust (extra credit): dark crust plates where
// slow fractal noise is high, glowing cracks between them where it is low;
// the melt churns (a second, warped lookup) and flickers, and the crust is lit
// by the light while the melt glows on its own.
// @param hot color 1.0 0.45 0.05 "molten colour"
// @param speed scalar 0 2 0.2 "how fast the melt churns"
// @param crust color 0.08 0.06 0.06 "cooled crust colour"
// @param scale scalar 0.1 4 1.2 "size of the crust plates"
// @param crust_amount scalar 0 1 0.55 "share of the surface under crust"
// @param glow scalar 0 6 2 "brightness of the melt"
// @param seed
#include "shading.glsl"
#include "params"

void main() {
    vec3 hot = P_hot;
    vec3 crust = P_crust;
    float speed = P_speed;
    float scale = P_scale;
    float amount = P_crust_amount;
    float glow = P_glow;

    float t = shader_time() * speed;
    vec3 p = v_model * scale * 0.45;
    vec4 slow = noise_aa(p + vec3(t * 0.04, 0.0, t * 0.03));
    // Cracks run along the zero crossings of slow noise; less crust, wider cracks.
    float d = abs(slow.r + slow.g - 1.0);
    float width = (1.0 - amount) * 0.12 + 0.008;
    float crack = smoothstep(width, width * 0.3, d);
    // and open pools of melt where the noise dips lowest
    float pool = smoothstep(0.36 + amount * 0.1, 0.3 + amount * 0.1, fbm(noise_aa(p * 0.5 + 0.37)));
    float melt = max(crack, pool);
    // The melt churns, warped by the slow field, and flickers.
    vec4 churn = noise_aa(p * 2.5 + (slow.rgb - 0.5) * 0.8 + vec3(0.0, t * 0.3, 0.0));
    float heat = clamp(fbm(churn) * 1.5 - 0.2, 0.0, 1.0);
    float flicker = 0.85 + 0.15 * sin(t * 11.0 + heat * 15.0);
    vec3 molten = mix(hot * vec3(0.9, 0.3, 0.1), hot * vec3(1.1, 1.6, 1.6) + vec3(0.1, 0.1, 0.0), heat) * glow * flicker;
    // Crust: dark rock, lit, glowing dull red close to the cracks.
    float grain = 0.7 + 0.6 * fbm(noise_aa(p * 3.0));
    float halo = smoothstep(width * 4.0, width, d) * 0.35;
    vec3 rock = diffuse(crust * grain) + hot * vec3(0.8, 0.2, 0.05) * halo * glow * 0.4;
    emit(mix(rock, molten, melt));
}
