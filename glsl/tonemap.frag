#version 450
// Tone mapping of the scene drawn at the view's size (see tonemap.glsl).
#include "tonemap.glsl"
