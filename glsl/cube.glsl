// Cube map faces and their texels, as the Vulkan specification lays them
// out (section 16.5.4, "Cube Map Face Selection and Transformations"):
// faces 0..5 are +x, -x, +y, -y, +z, -z; a face's s runs along its
// columns, t down its rows, both from -1 to 1 at its edges.

// The direction (not normalised) through the point (s, t) of `face`: the
// face selection table read backwards (+x: sc = -rz, tc = -ry, ...).
vec3 cube_point(int face, vec2 st) {
    float s = st.x;
    float t = st.y;
    if (face == 0) return vec3(1.0, -t, -s);
    if (face == 1) return vec3(-1.0, -t, s);
    if (face == 2) return vec3(s, 1.0, t);
    if (face == 3) return vec3(s, -1.0, -t);
    if (face == 4) return vec3(s, -t, 1.0);
    return vec3(-s, -t, -1.0);
}

// Where a texel's corner or centre lies on its face: texel coordinates
// (0 to size across the face) to s, t in -1 .. 1.
vec2 cube_st(vec2 at, float size) {
    return at / size * 2.0 - 1.0;
}

// The unit direction through the centre of `texel` of `face`, `size`
// texels wide.
vec3 cube_dir(ivec2 texel, int face, float size) {
    return normalize(cube_point(face, cube_st(vec2(texel) + 0.5, size)));
}

// The solid angle a texel at face point st covers, `size` texels across:
// its area (2 / size)^2 over the cube's unit-distance face, foreshortened,
// (1 + s^2 + t^2)^(-3/2). Over every texel of the six faces it sums to
// about 4 pi.
float cube_texel_solid_angle(vec2 st, float size) {
    float r2 = 1.0 + dot(st, st);
    float side = 2.0 / size;
    return side * side / (r2 * sqrt(r2));
}
