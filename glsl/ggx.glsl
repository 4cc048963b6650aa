// The Trowbridge-Reitz (GGX) distribution and how to sample it, shared by
// the environment's prefilter (env_prefilter.comp) and the split sum's
// lookup table (brdf_lut.comp). alpha is glTF's: perceptual roughness
// squared. After Karis, "Real Shading in Unreal Engine 4" (SIGGRAPH 2013
// course notes), which samples the half vector from D and forms the
// estimators used here.

const float PI = 3.14159265358979;

// The i-th of n points of the Hammersley set in the unit square: i / n and
// the radical inverse of i in base 2 (its bits reversed after the point).
vec2 hammersley(uint i, uint n) {
    return vec2(float(i) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
}

// D(h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2).
float ggx_distribution(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// A half vector about +z drawn with density D(h) (n.h): the inverse of the
// distribution's cumulative density in cos(theta), phi uniform.
vec3 ggx_half_vector(vec2 xi, float alpha) {
    float a2 = alpha * alpha;
    float phi = 2.0 * PI * xi.x;
    float cos_theta = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
    float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    return vec3(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}

// `h` (about +z) turned to lie about the unit vector n.
vec3 about(vec3 n, vec3 h) {
    vec3 up = abs(n.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 tx = normalize(cross(up, n));
    vec3 ty = cross(n, tx);
    return tx * h.x + ty * h.y + n * h.z;
}

// The height-correlated Smith masking-shadowing term over 4 (n.l) (n.v),
// as the glTF 2.0 specification's Appendix B writes V:
// 0.5 / (n.l sqrt((n.v)^2 (1 - a^2) + a^2) + n.v sqrt((n.l)^2 (1 - a^2) + a^2)).
float smith_visibility(float n_dot_l, float n_dot_v, float alpha) {
    float a2 = alpha * alpha;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    float sum = gv + gl;
    return sum > 0.0 ? 0.5 / sum : 0.0;
}
