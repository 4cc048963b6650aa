#version 450
// The background: the sky (a gradient from the horizon colour to the
// zenith colour, the ground colour below the horizon) read from the
// environment cube, which drew it once for this sky (env_sky.comp,
// sky.glsl), with a soft glow around the light added per pixel; and below the horizon the endless
// floor (where the scene has one), drawn per pixel: lit by the light with
// the scene's shadows, ruled every unit, and fogged into the horizon like
// every surface. Drawn after the meshes at depth 1, so it shades only
// empty pixels.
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
    // The sky is at infinity: the cube's level 0 (its radiance) in this
    // direction; the light's glow, which moves with the eye, per pixel.
    vec3 color = textureLod(environment, dir, 0.0).rgb;
    if (up >= 0.0) {
        color += sky_glow(s, dir, normalize(frame.light_pos.xyz - eye));
    }
    bool has_floor = frame.sky_horizon.w > 0.5;
    float height = frame.ground.w;
    if (up < 0.0 && has_floor) {
        // The cube holds the floor as the middle of the scene sees it;
        // from an eye at or below it, the ground colour past the floor.
        color = sky_below(s, up);
        if (eye.y > height) {
            float t = (height - eye.y) / up;
            vec3 p = eye + dir * t;
            float lit = light_visibility_at(p, vec3(0.0, 1.0, 0.0));
            color = floor_color(s, p, t, fwidth(p.xz), lit);
        }
    }
    out_color = vec4(color, 1.0);
}
