//! `--validate` when the validation layer is also forced on from outside
//! (VK_LOADER_LAYERS_ENABLE, as CI images and debugging setups do): the
//! loader's own "forced enabled" warnings are shown as the loader's and do
//! not fail the run; the layer's messages still count (src/render/debug.rs).

mod support;

#[test]
fn render_validates_with_the_layer_forced_on_from_outside() {
    let dir = support::scratch("validation_forced", "render");
    let out = dir.display().to_string();
    let o = support::inbetween(
        &[
            "render",
            "--validate",
            "--frames",
            "0..1",
            "--size",
            "64x48",
            "--out",
            &out,
        ],
        &[("VK_LOADER_LAYERS_ENABLE", "*validation*")],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // The loader did say it; the run printed it as the loader's.
    assert!(
        err.contains(
            "vulkan loader warning (GENERAL): Layer \"VK_LAYER_KHRONOS_validation\" forced enabled"
        ),
        "{err}"
    );
    assert!(
        !err.contains("vulkan warning") && !err.contains("vulkan error"),
        "{err}"
    );
    assert!(dir.join("frame_00001.png").exists());
}
