// The nine real spherical harmonics of bands 0 to 2 at a unit direction,
// in the order (l, m) = (0, 0), (1, -1), (1, 0), (1, 1), (2, -2), (2, -1),
// (2, 0), (2, 1), (2, 2), with their normalisations (Ramamoorthi and
// Hanrahan, "An Efficient Representation for Irradiance Environment
// Maps", SIGGRAPH 2001, equation 3, with x, y, z the direction's own).
// Shared by the projection (env_sh.comp) and ibl_diffuse (ibl.glsl).
#ifndef SH_GLSL
#define SH_GLSL
void sh9(vec3 d, out float y[9]) {
    y[0] = 0.282095;
    y[1] = 0.488603 * d.y;
    y[2] = 0.488603 * d.z;
    y[3] = 0.488603 * d.x;
    y[4] = 1.092548 * d.x * d.y;
    y[5] = 1.092548 * d.y * d.z;
    y[6] = 0.315392 * (3.0 * d.z * d.z - 1.0);
    y[7] = 1.092548 * d.x * d.z;
    y[8] = 0.546274 * (d.x * d.x - d.y * d.y);
}
#endif
