// The sky's look, written once for the two that draw it: the sky pass
// (sky.frag: the floor per pixel, seen from the eye) and the
// environment cube (env_sky.comp, per texel, seen from the middle of the
// scene). Plain functions of their inputs: nothing here reads a descriptor.

// What the sky is made of (linear colours; world space, y up).
struct SkyLook {
    vec3 zenith;      // straight up
    vec3 horizon;     // at the horizon, and the fog's colour
    vec3 ground;      // below the horizon, and the floor's colour
    vec3 light_pos;   // the point light
    vec3 light_color; // its colour times its intensity
    vec2 fog;         // fog's start and full distance from where it is seen
};

// Above the horizon, along the unit direction `dir`: the gradient from the
// horizon colour to the zenith colour.
vec3 sky_gradient(SkyLook s, vec3 dir) {
    return mix(s.horizon, s.zenith, pow(clamp(dir.y, 0.0, 1.0), 0.55));
}

// The soft glow around the light above the horizon (`to_light`: the unit
// direction toward it from the eye). Not in the environment cube: the light
// is near, so its glow depends on where it is seen from, and a surface's
// own highlight of it is the point light's, not the sky's.
vec3 sky_glow(SkyLook s, vec3 dir, vec3 to_light) {
    float glow = pow(max(dot(dir, to_light), 0.0), 24.0);
    return s.light_color * glow * 0.25;
}

// Below the horizon past any floor (up = dir.y < 0): the horizon colour
// melting into the ground's.
vec3 sky_below(SkyLook s, float up) {
    return mix(s.horizon, s.ground, smoothstep(0.0, 0.12, -up));
}

// Faint lines every unit and stronger ones every five at the floor point
// p (its x and z), anti-aliased by their footprint `w` (how far p moves
// from one pixel or texel to the next along each axis: fwidth(p) in a
// fragment shader) and faded where they get finer than a pixel.
float floor_lines(vec2 p, vec2 w) {
    float lines = 0.0;
    for (int i = 0; i < 2; i++) {
        float scale = i == 0 ? 1.0 : 0.2;
        vec2 q = p * scale;
        vec2 ws = w * scale;
        vec2 d = abs(fract(q - 0.5) - 0.5) / max(ws, vec2(1e-6));
        float line = 1.0 - min(min(d.x, d.y), 1.0);
        float fade = 1.0 - smoothstep(0.15, 0.5, max(ws.x, ws.y));
        lines = max(lines, line * fade * (i == 0 ? 0.35 : 0.6));
    }
    return lines;
}

// The endless floor at p, `t` along the ray from where it is seen: the
// ground colour, ruled, lit by the sky's mean (as the hemisphere ambient
// is) and by the light (times `visibility`, its shadow), fogged by `t`
// into the horizon like every surface.
vec3 floor_color(SkyLook s, vec3 p, float t, vec2 w, float visibility) {
    vec3 n = vec3(0.0, 1.0, 0.0);
    vec3 l = normalize(s.light_pos - p);
    float lit = max(dot(n, l), 0.0) * visibility;
    vec3 sky = mix(s.horizon, s.zenith, 0.5);
    vec3 albedo = s.ground * (1.0 - 0.35 * floor_lines(p.xz, w));
    vec3 color = albedo * (sky * 0.45 + s.light_color * lit);
    float f = smoothstep(s.fog.x, s.fog.y, t);
    return mix(color, s.horizon, f);
}
