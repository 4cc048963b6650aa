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

/// Adds "what we were doing" to a Vulkan or allocator error.
pub trait Context<T> {
    fn ctx(self, what: impl Into<String>) -> Result<T>;
}

impl<T> Context<T> for std::result::Result<T, vk::Result> {
    fn ctx(self, what: impl Into<String>) -> Result<T> {
        self.map_err(|result| RenderError::Vk {
            context: what.into(),
            result,
        })
    }
}

impl<T> Context<T> for std::result::Result<T, gpu_allocator::AllocationError> {
    fn ctx(self, what: impl Into<String>) -> Result<T> {
        self.map_err(|source| RenderError::Alloc {
            context: what.into(),
            source,
        })
    }
}
