//! The playback window and editor: the editor state and its commands
//! ([`editor`]), the egui panel that draws it ([`ui`]), and the winit loop
//! that drives the renderer into a swapchain ([`window`]); beside them the
//! adaptive viewport ([`adaptive`]: View > Quality's governor) and the
//! recovery of unsaved work when the display goes ([`recovery`]).

pub mod adaptive;
pub mod editor;
pub mod gizmo;
pub mod history;
pub mod recovery;
pub mod ui;
pub mod watch;
pub mod window;
