#version 450
// Tone mapping of a scene drawn smaller than the view, scaled up bilinearly
// (the viewport's lowered frames; see tonemap.glsl).
#define SCALED
#include "tonemap.glsl"
