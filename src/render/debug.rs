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

/// The loader's own messages carry this id name; the layers' carry a VUID
/// or another id of their own.
const LOADER_MESSAGE: &CStr = c"Loader Message";

/// The debug-utils callback. `user_data` points at the context's `Reports`,
/// which outlives the messenger. Prints the message and counts it.
///
/// Only the layers' warnings and errors count: the loader's (such as
/// "forced enabled due to env var" when VK_LOADER_LAYERS_ENABLE turns the
/// validation layer on from outside) say how the instance was set up, not
/// that we used Vulkan wrongly. They are printed as the loader's.
pub(crate) unsafe extern "system" fn messenger_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the call's duration;
    // user_data is the Arc<Reports> pointer we registered, kept alive by the
    // context until after the messenger is destroyed.
    let (message, from_loader, reports) = unsafe {
        let message = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".into()
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy()
        };
        let from_loader = !data.is_null()
            && !(*data).p_message_id_name.is_null()
            && CStr::from_ptr((*data).p_message_id_name) == LOADER_MESSAGE;
        (message, from_loader, (user_data as *const Reports).as_ref())
    };
    let (level, count) = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        ("error", reports.map(|r| &r.errors))
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        ("warning", reports.map(|r| &r.warnings))
    } else {
        ("info", None)
    };
    if from_loader {
        eprintln!("vulkan loader {level} ({kind:?}): {message}");
    } else {
        if let Some(count) = count {
            count.fetch_add(1, Ordering::SeqCst);
        }
        eprintln!("vulkan {level} ({kind:?}): {message}");
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    type Severity = vk::DebugUtilsMessageSeverityFlagsEXT;
    type Kind = vk::DebugUtilsMessageTypeFlagsEXT;

    /// Sends one message through the callback as a layer or the loader would.
    fn send(reports: &Reports, severity: Severity, kind: Kind, id: Option<&CStr>) {
        let mut data = vk::DebugUtilsMessengerCallbackDataEXT::default().message(c"test message");
        if let Some(id) = id {
            data = data.message_id_name(id);
        }
        // SAFETY: valid callback data and a Reports that outlives the call.
        let r = unsafe {
            messenger_callback(
                severity,
                kind,
                &data,
                reports as *const Reports as *mut c_void,
            )
        };
        assert_eq!(r, vk::FALSE, "never abort the call");
    }

    fn counts(r: &Reports) -> (u32, u32) {
        (
            r.errors.load(Ordering::SeqCst),
            r.warnings.load(Ordering::SeqCst),
        )
    }

    #[test]
    fn the_loaders_messages_do_not_count() {
        let r = Reports::default();
        send(&r, Severity::WARNING, Kind::GENERAL, Some(LOADER_MESSAGE));
        send(&r, Severity::ERROR, Kind::GENERAL, Some(LOADER_MESSAGE));
        assert_eq!(counts(&r), (0, 0));
        assert_eq!(r.total(), 0);
    }

    #[test]
    fn every_layer_warning_and_error_counts() {
        let r = Reports::default();
        let vuid = c"VUID-vkCmdDraw-None-08600";
        send(&r, Severity::ERROR, Kind::VALIDATION, Some(vuid));
        assert_eq!(counts(&r), (1, 0));
        send(&r, Severity::WARNING, Kind::VALIDATION, Some(vuid));
        send(
            &r,
            Severity::WARNING,
            Kind::PERFORMANCE,
            Some(c"BestPractices-x"),
        );
        // A layer's GENERAL warning is still the layer's, as is one without an id.
        send(
            &r,
            Severity::WARNING,
            Kind::GENERAL,
            Some(c"WARNING-CreateInstance-x"),
        );
        send(&r, Severity::WARNING, Kind::VALIDATION, None);
        assert_eq!(counts(&r), (1, 4));
        // Information is printed, never counted.
        send(&r, Severity::INFO, Kind::VALIDATION, Some(vuid));
        send(&r, Severity::VERBOSE, Kind::GENERAL, None);
        assert_eq!(counts(&r), (1, 4));
        assert_eq!(r.total(), 5);
        assert_eq!(
            r.summary(),
            "1 validation errors, 4 validation warnings, 0 leaked allocations"
        );
    }

    #[test]
    fn leaks_count_in_the_total() {
        let r = Reports::default();
        r.leaked_allocations.store(2, Ordering::SeqCst);
        send(&r, Severity::WARNING, Kind::VALIDATION, None);
        assert_eq!(r.total(), 3);
    }
}
