//! Errors of the renderer: what failed, in words a user can act on.

use ash::vk;

/// What Debian installs a working Vulkan stack with.
pub const INSTALL_HINT: &str = "install a Vulkan loader and driver (Debian: sudo apt-get install libvulkan1 mesa-vulkan-drivers)";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("cannot load the Vulkan loader ({0}); {INSTALL_HINT}")]
    NoLoader(String),
    #[error("no Vulkan driver answered ({0}); {INSTALL_HINT}")]
    NoDriver(vk::Result),
    #[error("no Vulkan 1.3 device with graphics{extra} was found{found}; {INSTALL_HINT}")]
    NoDevice { extra: &'static str, found: String },
    #[error("no Vulkan device matches `{wanted}`; devices: {found}")]
    DeviceNotFound { wanted: String, found: String },
    #[error(
        "validation was asked for but VK_LAYER_KHRONOS_validation is not installed \
         (Debian: sudo apt-get install vulkan-validationlayers)"
    )]
    NoValidationLayer,
    /// The device stopped working (a driver reset or crash, a GPU hang):
    /// nothing made from it works any more, and waiting on it returns at once.
    #[error(
        "{context}: the Vulkan device was lost (the driver reset or crashed); \
         inbetween cannot go on with it"
    )]
    DeviceLost { context: String },
    /// Out of GPU memory (a Vulkan call or the allocator said so).
    #[error("{context}: out of GPU memory")]
    OutOfDeviceMemory { context: String },
    #[error("{context}: out of memory")]
    OutOfHostMemory { context: String },
    /// The window changed under the swapchain: recreate it and draw again.
    #[error("{context}: the window surface is out of date")]
    SurfaceOutOfDate { context: String },
    /// The window went away under the swapchain.
    #[error("{context}: the window surface was lost (the window is gone)")]
    SurfaceLost { context: String },
    /// Any other Vulkan failure.
    #[error("{context}: {result}")]
    Vk { context: String, result: vk::Result },
    #[error("{context}: {source}")]
    Alloc {
        context: String,
        source: gpu_allocator::AllocationError,
    },
    #[error("{0}")]
    Other(String),
}

pub type Result<T, E = RenderError> = std::result::Result<T, E>;

impl RenderError {
    /// A Vulkan result with what we were doing: the one place where results
    /// that need their own handling get their own variant (as wgpu-hal's
    /// `map_host_device_oom_and_lost_err` does).
    pub fn vk(context: impl Into<String>, result: vk::Result) -> RenderError {
        let context = context.into();
        match result {
            vk::Result::ERROR_DEVICE_LOST => RenderError::DeviceLost { context },
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => RenderError::OutOfDeviceMemory { context },
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => RenderError::OutOfHostMemory { context },
            vk::Result::ERROR_OUT_OF_DATE_KHR => RenderError::SurfaceOutOfDate { context },
            vk::Result::ERROR_SURFACE_LOST_KHR => RenderError::SurfaceLost { context },
            result => RenderError::Vk { context, result },
        }
    }

    /// The device is gone: the program cannot draw again and should end.
    pub fn is_device_lost(&self) -> bool {
        matches!(self, RenderError::DeviceLost { .. })
    }
}

/// Adds "what we were doing" to a Vulkan or allocator error.
pub trait Context<T> {
    fn ctx(self, what: impl Into<String>) -> Result<T>;
}

impl<T> Context<T> for std::result::Result<T, vk::Result> {
    fn ctx(self, what: impl Into<String>) -> Result<T> {
        match self {
            Ok(v) => match fault::injected() {
                None => Ok(v),
                Some(fault) => {
                    let what = what.into();
                    match fault.hit(&what) {
                        Some(result) => Err(RenderError::vk(what, result)),
                        None => Ok(v),
                    }
                }
            },
            Err(result) => Err(RenderError::vk(what, result)),
        }
    }
}

impl<T> Context<T> for std::result::Result<T, gpu_allocator::AllocationError> {
    fn ctx(self, what: impl Into<String>) -> Result<T> {
        self.map_err(|source| match source {
            gpu_allocator::AllocationError::OutOfMemory => RenderError::OutOfDeviceMemory {
                context: what.into(),
            },
            source => RenderError::Alloc {
                context: what.into(),
                source,
            },
        })
    }
}

/// Failures on demand, to test what the program does on errors no driver
/// gives when asked (a lost device): `INBETWEEN_FAULT=RESULT@WHAT#N` makes
/// the N-th (default first) Vulkan call whose context contains WHAT fail
/// with RESULT, one of DEVICE_LOST, OUT_OF_DEVICE_MEMORY, OUT_OF_HOST_MEMORY,
/// OUT_OF_DATE, SURFACE_LOST. Read once; unset, it costs one load per call.
mod fault {
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicU64, Ordering};

    use ash::vk;

    pub struct Fault {
        result: vk::Result,
        what: String,
        nth: u64,
        seen: AtomicU64,
    }

    impl Fault {
        fn parse(spec: &str) -> Option<Fault> {
            let (result, rest) = spec.split_once('@')?;
            let (what, nth) = match rest.rsplit_once('#') {
                Some((w, n)) => (w, n.parse().ok()?),
                None => (rest, 1),
            };
            let result = match result {
                "DEVICE_LOST" => vk::Result::ERROR_DEVICE_LOST,
                "OUT_OF_DEVICE_MEMORY" => vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
                "OUT_OF_HOST_MEMORY" => vk::Result::ERROR_OUT_OF_HOST_MEMORY,
                "OUT_OF_DATE" => vk::Result::ERROR_OUT_OF_DATE_KHR,
                "SURFACE_LOST" => vk::Result::ERROR_SURFACE_LOST_KHR,
                _ => return None,
            };
            Some(Fault {
                result,
                what: what.to_string(),
                nth,
                seen: AtomicU64::new(0),
            })
        }

        /// The result to fail this call with, if it is the one.
        pub fn hit(&self, what: &str) -> Option<vk::Result> {
            let matches = what.contains(&self.what);
            (matches && self.seen.fetch_add(1, Ordering::Relaxed) + 1 == self.nth)
                .then_some(self.result)
        }
    }

    pub fn injected() -> Option<&'static Fault> {
        static FAULT: OnceLock<Option<Fault>> = OnceLock::new();
        FAULT
            .get_or_init(|| {
                let spec = std::env::var("INBETWEEN_FAULT").ok()?;
                let fault = Fault::parse(&spec);
                if fault.is_none() {
                    eprintln!("inbetween: INBETWEEN_FAULT={spec} is not RESULT@WHAT#N; ignored");
                }
                fault
            })
            .as_ref()
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn a_fault_hits_the_nth_matching_call_once() {
            let f = Fault::parse("DEVICE_LOST@submitting#2").unwrap();
            assert_eq!(f.hit("submitting a frame"), None);
            assert_eq!(f.hit("creating a buffer"), None);
            assert_eq!(
                f.hit("submitting a frame"),
                Some(vk::Result::ERROR_DEVICE_LOST)
            );
            assert_eq!(f.hit("submitting a frame"), None);
            let f = Fault::parse("SURFACE_LOST@acquiring").unwrap();
            assert_eq!(
                f.hit("acquiring an image"),
                Some(vk::Result::ERROR_SURFACE_LOST_KHR)
            );
            for bad in ["DEVICE_LOST", "LOST@x", "DEVICE_LOST@x#two"] {
                assert!(Fault::parse(bad).is_none(), "{bad}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_that_need_handling_get_their_own_variant() {
        let e = |r: vk::Result| Err::<(), _>(r).ctx("submitting a frame").unwrap_err();
        assert!(matches!(
            e(vk::Result::ERROR_DEVICE_LOST),
            RenderError::DeviceLost { context } if context == "submitting a frame"
        ));
        assert!(e(vk::Result::ERROR_DEVICE_LOST).is_device_lost());
        assert!(matches!(
            e(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY),
            RenderError::OutOfDeviceMemory { .. }
        ));
        assert!(matches!(
            e(vk::Result::ERROR_OUT_OF_HOST_MEMORY),
            RenderError::OutOfHostMemory { .. }
        ));
        assert!(matches!(
            e(vk::Result::ERROR_OUT_OF_DATE_KHR),
            RenderError::SurfaceOutOfDate { .. }
        ));
        assert!(matches!(
            e(vk::Result::ERROR_SURFACE_LOST_KHR),
            RenderError::SurfaceLost { .. }
        ));
        let other = e(vk::Result::ERROR_FORMAT_NOT_SUPPORTED);
        assert!(!other.is_device_lost());
        assert!(matches!(
            other,
            RenderError::Vk {
                result: vk::Result::ERROR_FORMAT_NOT_SUPPORTED,
                ..
            }
        ));
        assert_eq!(
            e(vk::Result::ERROR_DEVICE_LOST).to_string(),
            "submitting a frame: the Vulkan device was lost (the driver reset or crashed); \
             inbetween cannot go on with it"
        );
        assert_eq!(
            e(vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).to_string(),
            "submitting a frame: out of GPU memory"
        );
        assert_eq!(
            e(vk::Result::ERROR_OUT_OF_HOST_MEMORY).to_string(),
            "submitting a frame: out of memory"
        );
        assert_eq!(
            e(vk::Result::ERROR_SURFACE_LOST_KHR).to_string(),
            "submitting a frame: the window surface was lost (the window is gone)"
        );
        assert_eq!(Ok::<_, vk::Result>(7).ctx("x").unwrap(), 7);
    }

    #[test]
    fn the_allocator_running_out_is_out_of_gpu_memory() {
        let e = Err::<(), _>(gpu_allocator::AllocationError::OutOfMemory)
            .ctx("allocating a buffer")
            .unwrap_err();
        assert!(matches!(e, RenderError::OutOfDeviceMemory { .. }), "{e:?}");
        let e = Err::<(), _>(gpu_allocator::AllocationError::FailedToMap("x".into()))
            .ctx("mapping")
            .unwrap_err();
        assert!(matches!(e, RenderError::Alloc { .. }), "{e:?}");
    }
}
