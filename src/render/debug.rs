//! The validation messenger (counts warnings and errors, never panics) and
//! object naming.

use std::ffi::{CStr, c_void};
use std::sync::atomic::{AtomicU32, Ordering};

use ash::vk;

/// Counts of what the validation layer and the allocator reported. Shared
/// (in an `Arc`) so that a test can read it after the context is gone, which
/// is when leak reports arrive.
#[derive(Debug, Default)]
pub struct Reports {
    pub warnings: AtomicU32,
    pub errors: AtomicU32,
    /// Allocations still alive when the allocator was dropped.
    pub leaked_allocations: AtomicU32,
}

impl Reports {
    /// Warnings, errors and leaks, summed: zero means clean.
    pub fn total(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
            + self.errors.load(Ordering::SeqCst)
            + self.leaked_allocations.load(Ordering::SeqCst)
    }

    pub fn summary(&self) -> String {
        format!(
            "{} validation errors, {} validation warnings, {} leaked allocations",
            self.errors.load(Ordering::SeqCst),
            self.warnings.load(Ordering::SeqCst),
            self.leaked_allocations.load(Ordering::SeqCst)
        )
    }
}

/// The debug-utils callback. `user_data` points at the context's `Reports`,
/// which outlives the messenger. Prints the message and counts it.
pub(crate) unsafe extern "system" fn messenger_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the call's duration;
    // user_data is the Arc<Reports> pointer we registered, kept alive by the
    // context until after the messenger is destroyed.
    let (message, reports) = unsafe {
        let message = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".into()
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy()
        };
        (message, (user_data as *const Reports).as_ref())
    };
    let level = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        if let Some(r) = reports {
            r.errors.fetch_add(1, Ordering::SeqCst);
        }
        "error"
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        if let Some(r) = reports {
            r.warnings.fetch_add(1, Ordering::SeqCst);
        }
        "warning"
    } else {
        "info"
    };
    eprintln!("vulkan {level} ({kind:?}): {message}");
    vk::FALSE
}

/// Names Vulkan objects for validation messages and tools (no-op without debug utils).
#[derive(Clone)]
pub struct Namer {
    pub(crate) utils: Option<ash::ext::debug_utils::Device>,
}

impl Namer {
    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(utils) = &self.utils else { return };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: the handle belongs to this device and is alive.
        // Naming is best effort: a failure only loses a label.
        let _ = unsafe { utils.set_debug_utils_object_name(&info) };
    }
}
