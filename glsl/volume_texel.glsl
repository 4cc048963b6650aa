// The volume pass drawn smaller than the scene (src/render/passes/volume.rs):
// frame.camera_pos.w is its divisor d (1 when it is drawn at the scene's
// size). Its pixel (i, j) stands for the scene's d x d pixels from (d i, d j)
// and marches to the scene's depth at one of them, `volume_texel`; the
// upsample (volume_upsample.frag) reads that same depth back to weigh it.
// Needs common.glsl.

int volume_divisor() {
    return max(int(frame.camera_pos.w), 1);
}

// The scene's pixel whose depth the volume's pixel `lo` marches to: the
// block's centre (its lower right of the four at d = 2), kept within the
// scene's rectangle. At d = 1, `lo` itself.
ivec2 volume_texel(ivec2 lo) {
    int d = volume_divisor();
    ivec2 first = ivec2(frame.viewport.xy);
    ivec2 last = first + ivec2(frame.viewport.zw) - 1;
    return clamp(lo * d + d / 2, first, last);
}
