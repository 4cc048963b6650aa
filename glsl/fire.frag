#version 450
// Fire (spec §3.2): model-space position samples the noise volume, scrolled
// upward over time; a first lookup displaces the second (recursive sampling)
// for turbulence; the octaves are summed with abs() creases; the result picks
// between FireColor2 (cool edge) and FireColor1 (hot core). It fades out in -y:
// black at model y = -1, fully visible at y = 1.
// params: color1, speed, color2, scale, turbulence, crease, intensity
#include "shading.glsl"

void main() {
    vec3 color1 = COLOR_A;
    vec3 color2 = COLOR_B;
    float speed = SCALAR_0;
    float scale = SCALAR_1;
    float turbulence = SCALAR_2;
    float crease = SCALAR_3;
    float intensity = SCALAR_4;

    float t = shader_time() * speed;
    // Flames rise: the lookup slides down through the volume over time, and
    // y is sampled at half rate so the tongues come out tall.
    vec3 p = vec3(v_model.x, v_model.y * 0.5 - t, v_model.z) * scale * 0.4;
    // noise(p + noise(p)): a slower, coarser lookup bends the second one.
    vec4 warp = noise(p * 0.6 + vec3(0.0, t * 0.15, 0.0));
    vec3 q = p + (warp.rgb - 0.5) * turbulence;
    vec4 n = noise(q);
    // Octaves folded at `crease` and summed: small along the creases, which
    // become the bright tongues; large between them, which go dark.
    float flame = clamp(1.0 - 2.0 * creased(n, crease), 0.0, 1.0);
    vec3 color = color2 * smoothstep(0.05, 0.45, flame);
    color = mix(color, color1, smoothstep(0.35, 0.85, flame));
    color += vec3(1.0, 0.95, 0.8) * smoothstep(0.8, 1.0, flame) * 0.6;
    // Fade out toward y = -1 (black) from y = 1 (full), quadratically so that
    // the lower part reads as dark and not as dim.
    float fade = clamp((v_model.y + 1.0) * 0.5, 0.0, 1.0);
    fade *= fade;
    emit(color * intensity * fade);
}
