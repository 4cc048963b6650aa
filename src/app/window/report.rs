//! --report: what a script driving the window needs to know (where the
//! panel laid out the view, the timeline and the graph editor, the camera,
//! the frame, the selection, undo and redo, messages, how far a still
//! picture got), written atomically whenever it changes.

use anyhow::{Context as _, Result};

use super::App;

impl App {
    /// --report: what a script driving the window needs to know; rewritten
    /// when it changes, and over the first ten frames while the layout settles.
    pub(super) fn write_report(&mut self) -> Result<()> {
        let Some(path) = &self.opts.report else {
            return Ok(());
        };
        let e = &self.editor;
        let camera = e.view_camera();
        let selected = e.selected();
        let layout = self.layout;
        let report = serde_json::json!({
            "viewport": self.viewport.map(|r| [r.min.x, r.min.y, r.width(), r.height()]),
            "timeline": layout.map(|l| {
                let t = l.timeline;
                [t.min.x, t.min.y, t.max.x, t.max.y]
            }),
            // From the last layout: asking X for the size would fail once the
            // window is destroyed from outside (winit panics then).
            "window_points": layout.map(|l| [l.screen.width(), l.screen.height()]),
            "graph": layout.and_then(|l| l.graph).map(|(r, v)| serde_json::json!({
                "plot": [r.min.x, r.min.y, r.max.x, r.max.y],
                "start": v.start, "frames_per_point": v.frames_per_point,
                "top": v.top, "values_per_point": v.values_per_point })),
            "track": layout.and_then(|l| l.track).map(|t| {
                let r = |r: egui::Rect| [r.min.x, r.min.y, r.max.x, r.max.y];
                serde_json::json!({ "lane": r(t.lane), "last": t.last, "add": r(t.add),
                                    "fade": t.fade.map(r) })
            }),
            "strips": e.doc().strips.iter().map(ToString::to_string).collect::<Vec<_>>(),
            "clip": e.doc().active_clip(),
            "menu_open": layout.map(|l| l.menu_open),
            "pixels_per_point": self.window.as_ref().map(|w| w.scale_factor()),
            "camera": { "eye": camera.eye.to_array(), "target": camera.target.to_array(),
                        "fov_deg": camera.fov_y_deg },
            "frame": e.frame(),
            "selected": selected.map(|n| e.node_name(n)),
            "transform": selected.map(|n| {
                let t = e.transform(n);
                serde_json::json!({ "translation": t.translation.to_array(),
                    "rotation_deg": t.rotation_deg.to_array(), "scale": t.scale.to_array(),
                    "unkeyed": e.is_unkeyed(n) })
            }),
            "dirty": e.is_dirty(),
            "unsaved": e.has_unsaved_work(),
            "undo": e.history().undo_label(),
            "redo": e.history().redo_label(),
            "message": e.prompts().message.as_ref().map(|m| m.text.clone()),
            "shader_error": e.prompts().shader_error.clone(),
            "presented": self.stats.frames.min(10),
            // A still picture being drawn band by band: [bands drawn, bands].
            "refining": self.gpu.as_ref().and_then(|g| g.refining()).map(|(d, n)| [d, n]),
        });
        let text = serde_json::to_string_pretty(&report).expect("JSON");
        if self.last_report.as_ref() == Some(&text) {
            return Ok(());
        }
        self.last_report = Some(text.clone());
        crate::common::atomic_file::write_atomically(path, |f| {
            std::io::Write::write_all(f, text.as_bytes())
        })
        .with_context(|| format!("writing the report {}", path.display()))
    }
}
