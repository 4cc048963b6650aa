//! The playback window and editor: the editor state and its commands
//! ([`editor`]), the egui panel that draws it ([`ui`]), and the winit loop
//! that drives the renderer into a swapchain ([`window`]).

pub mod editor;
pub mod gizmo;
pub mod history;
pub mod lost;
pub mod quality;
pub mod ui;
pub mod watch;
pub mod window;
