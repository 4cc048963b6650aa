#version 450
// The background: the sky (a gradient from the horizon colour to the
// zenith colour, the ground colour below the horizon) with a soft glow
// around the light, and below the horizon the endless floor (where the
// scene has one): lit by the light with the scene's shadows, ruled every
// unit, and fogged into the horizon like every surface. All of it per
// pixel, from sky.glsl, which the environment cube (env_sky.comp) draws
// the same sky from: read from the 64-texel cube, the gradient stepped
// at the horizon, where pow(y, 0.55) is steepest. Drawn after the meshes
// at depth 1, so it shades only empty pixels.
#include "common.glsl"
#include "sky.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = 0) out vec4 out_color;

void main() {
    vec4 far = frame.inv_view_proj * vec4(v_ndc, 1.0, 1.0);
    vec3 eye = frame.camera_pos.xyz;
    vec3 dir = normalize(far.xyz / far.w - eye);
    float up = dir.y;
    SkyLook s = SkyLook(frame.sky_zenith.rgb, frame.sky_horizon.rgb, frame.ground.rgb,
                        frame.light_pos.xyz, frame.light_color.rgb, frame.fog.xy);
    vec3 color = up >= 0.0
        ? sky_gradient(s, dir) + sky_glow(s, dir, normalize(frame.light_pos.xyz - eye))
        : sky_below(s, up);
    bool has_floor = frame.sky_horizon.w > 0.5;
    float height = frame.ground.w;
    if (up < 0.0 && has_floor && eye.y > height) {
        float t = (height - eye.y) / up;
        vec3 p = eye + dir * t;
        float lit = light_visibility_at(p, vec3(0.0, 1.0, 0.0));
        color = floor_color(s, p, t, fwidth(p.xz), lit);
    }
    out_color = vec4(color, 1.0);
}
