//! Instance, device, queue and allocator: what every other render object
//! borrows. Its `Drop` waits for the device and destroys in reverse order:
//! command pool, allocator, device, surface, messenger, instance. The objects
//! that borrow it (buffers, images, pipelines) have no `Drop`: their owners
//! destroy them explicitly before the context goes (`Headless` and
//! `WindowRenderer` do so in theirs). `Partial` undoes a start that failed
//! halfway.

use std::ffi::{CStr, CString, c_char};
use std::mem::ManuallyDrop;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::debug::{Namer, Reports, messenger_callback};
use super::error::{Context as _, RenderError, Result};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to set up Vulkan.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation.
    /// Also turned on by INBETWEEN_VALIDATE=1.
    pub validate: bool,
    /// Pick the device whose name contains this (case-insensitive). Falls back
    /// to INBETWEEN_DEVICE, then to discrete > integrated > virtual > CPU.
    pub device: Option<String>,
}

/// A window to present to: the context creates its surface and picks a
/// device and queue that can present to it.
#[derive(Clone, Copy)]
pub struct WindowHandles {
    pub display: RawDisplayHandle,
    pub window: RawWindowHandle,
}

pub struct Context {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    reports: Arc<Reports>,
    /// The window surface, when made for a window.
    pub surface: Option<(ash::khr::surface::Instance, vk::SurfaceKHR)>,
    pub physical: vk::PhysicalDevice,
    pub device_name: String,
    pub limits: vk::PhysicalDeviceLimits,
    pub device: ash::Device,
    pub queue_family: u32,
    pub queue: vk::Queue,
    pub namer: Namer,
    pub validation: bool,
    allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    once_pool: Mutex<vk::CommandPool>,
}

/// Warnings and errors of every type go to [`messenger_callback`], counted in `reports`.
fn messenger_info(reports: &Arc<Reports>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(messenger_callback))
        .user_data(Arc::as_ptr(reports) as *mut _)
}

fn env_flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0")
}

struct Candidate {
    physical: vk::PhysicalDevice,
    name: String,
    kind: vk::PhysicalDeviceType,
    queue_family: Option<u32>,
    api: u32,
    features_ok: bool,
    limits: vk::PhysicalDeviceLimits,
}

fn rank(kind: vk::PhysicalDeviceType) -> u8 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

impl Context {
    pub fn new(options: &ContextOptions, window: Option<WindowHandles>) -> Result<Context> {
        // SAFETY: loading the system's Vulkan loader; it stays loaded while `entry` lives.
        let entry =
            unsafe { ash::Entry::load() }.map_err(|e| RenderError::NoLoader(e.to_string()))?;
        let validate = options.validate || env_flag("INBETWEEN_VALIDATE");
        let reports = Arc::new(Reports::default());

        // ---- instance
        let extensions = InstanceExtensions::new(&entry, validate, window)?;
        let instance = create_instance(&entry, validate, &extensions, &reports)?;
        // From here on, a failure must clean up what exists: build a partial
        // context step by step and let its Drop do that.
        let mut partial = Partial {
            entry: &entry,
            instance: &instance,
            debug: None,
            surface: None,
            device: None,
        };
        let debug = if extensions.debug_utils {
            let utils = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // SAFETY: valid create info; destroyed in Drop before the instance.
            match unsafe { utils.create_debug_utils_messenger(&messenger_info(&reports), None) } {
                Ok(m) => Some((utils, m)),
                Err(e) => return Err(e).ctx("creating the debug messenger"),
            }
        } else {
            None
        };
        partial.debug = debug.clone();
        let surface = match window {
            Some(w) => {
                let loader = ash::khr::surface::Instance::new(&entry, &instance);
                // SAFETY: the handles come from a live window that outlives the context.
                let s = unsafe {
                    ash_window::create_surface(&entry, &instance, w.display, w.window, None)
                }
                .ctx("creating the window surface")?;
                partial.surface = Some((loader.clone(), s));
                Some((loader, s))
            }
            None => None,
        };

        // ---- device
        let chosen = Self::pick_device(&instance, options, surface.as_ref())?;
        let device = create_device(&instance, &chosen, surface.is_some())?;
        partial.device = Some(device.clone());
        let queue_family = chosen.queue_family.expect("picked with a queue");
        // SAFETY: the queue exists: we asked for one in this family.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let namer = Namer {
            utils: extensions
                .debug_utils
                .then(|| ash::ext::debug_utils::Device::new(&instance, &device)),
        };
        // Dropped, should the command pool fail, before `partial` destroys the device.
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: chosen.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .ctx("creating the memory allocator")?;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(
                vk::CommandPoolCreateFlags::TRANSIENT
                    | vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER,
            );
        // SAFETY: valid create info; destroyed in Drop.
        let once_pool = match unsafe { device.create_command_pool(&pool_info, None) } {
            Ok(p) => p,
            Err(e) => return Err(e).ctx("creating a command pool"),
        };
        std::mem::forget(partial); // the context owns everything now
        let ctx = Context {
            entry,
            instance,
            debug,
            reports,
            surface,
            physical: chosen.physical,
            device_name: chosen.name,
            limits: chosen.limits,
            device,
            queue_family,
            queue,
            namer,
            validation: validate,
            allocator: ManuallyDrop::new(Arc::new(Mutex::new(allocator))),
            once_pool: Mutex::new(once_pool),
        };
        ctx.namer.name(ctx.device.handle(), "inbetween device");
        ctx.namer.name(ctx.queue, "main queue");
        ctx.namer.name(once_pool, "one-shot command pool");
        Ok(ctx)
    }

    fn pick_device(
        instance: &ash::Instance,
        options: &ContextOptions,
        surface: Option<&(ash::khr::surface::Instance, vk::SurfaceKHR)>,
    ) -> Result<Candidate> {
        // SAFETY: plain queries on a live instance.
        let physicals =
            unsafe { instance.enumerate_physical_devices() }.map_err(RenderError::NoDriver)?;
        let mut candidates: Vec<Candidate> = physicals
            .into_iter()
            .map(|physical| {
                // SAFETY: plain queries on an enumerated device.
                let props = unsafe { instance.get_physical_device_properties(physical) };
                // SAFETY: as above, a query on an enumerated device.
                let families =
                    unsafe { instance.get_physical_device_queue_family_properties(physical) };
                let mut v13 = vk::PhysicalDeviceVulkan13Features::default();
                let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v13);
                // SAFETY: `physical` was enumerated from this live instance; `f2` and its chained
                // `v13` are live locals.
                unsafe { instance.get_physical_device_features2(physical, &mut f2) };
                let features_ok = v13.dynamic_rendering == vk::TRUE
                    && v13.synchronization2 == vk::TRUE
                    && v13.maintenance4 == vk::TRUE;
                let queue_family = families.iter().enumerate().position(|(i, f)| {
                    let flags = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
                    f.queue_flags.contains(flags)
                        && surface.is_none_or(|(loader, s)| {
                            // SAFETY: the surface is alive.
                            unsafe {
                                loader.get_physical_device_surface_support(physical, i as u32, *s)
                            }
                            .unwrap_or(false)
                        })
                });
                Candidate {
                    physical,
                    name: props
                        .device_name_as_c_str()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                    kind: props.device_type,
                    queue_family: queue_family.map(|q| q as u32),
                    api: props.api_version,
                    features_ok,
                    limits: props.limits,
                }
            })
            .collect();
        let listing = |c: &[Candidate]| {
            if c.is_empty() {
                "none".to_string()
            } else {
                c.iter()
                    .map(|c| {
                        format!(
                            "{} (Vulkan {}.{})",
                            c.name,
                            vk::api_version_major(c.api),
                            vk::api_version_minor(c.api)
                        )
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        let found = listing(&candidates);
        let wanted = options.device.clone().or_else(|| {
            std::env::var("INBETWEEN_DEVICE")
                .ok()
                .filter(|s| !s.is_empty())
        });
        if let Some(w) = &wanted {
            let lower = w.to_lowercase();
            candidates.retain(|c| c.name.to_lowercase().contains(&lower));
            if candidates.is_empty() {
                return Err(RenderError::DeviceNotFound {
                    wanted: w.clone(),
                    found,
                });
            }
        }
        candidates
            .retain(|c| c.api >= vk::API_VERSION_1_3 && c.features_ok && c.queue_family.is_some());
        candidates.sort_by_key(|c| rank(c.kind));
        candidates.into_iter().next().ok_or(RenderError::NoDevice {
            extra: if surface.is_some() {
                " and presentation to this window"
            } else {
                ""
            },
            found: if found == "none" {
                String::new()
            } else {
                format!(" (found: {found})")
            },
        })
    }

    /// The shared allocator. egui's renderer keeps a clone; drop it before the context.
    pub fn allocator(&self) -> &Arc<Mutex<Allocator>> {
        &self.allocator
    }

    /// Locks the allocator (a poisoned lock is still usable: allocation state is consistent).
    pub fn alloc(&self) -> MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// What validation and the allocator reported; read it after dropping the context.
    pub fn reports(&self) -> Arc<Reports> {
        self.reports.clone()
    }

    /// Records commands with `record`, submits them and waits: for uploads at start-up.
    pub fn submit_once(&self, name: &str, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let pool = self.once_pool.lock().unwrap_or_else(|e| e.into_inner());
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(*pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is externally synchronised by the mutex held here.
        let cmd = unsafe { self.device.allocate_command_buffers(&info) }
            .ctx(format!("allocating commands for {name}"))?[0];
        self.namer.name(cmd, name);
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: a fresh command buffer from our pool.
            unsafe { self.device.begin_command_buffer(cmd, &begin) }.ctx(name.to_string())?;
            record(cmd);
            // SAFETY: `cmd` was begun above and `record` left it recording.
            unsafe { self.device.end_command_buffer(cmd) }.ctx(name.to_string())?;
            // SAFETY: valid create info; the fence is destroyed below.
            let fence = unsafe {
                self.device
                    .create_fence(&vk::FenceCreateInfo::default(), None)
            }
            .ctx(name.to_string())?;
            self.namer.name(fence, name);
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            // SAFETY: `cmd` was ended just above and `fence` is fresh and unsignalled; the
            // once-pool lock held here serialises these one-off submissions.
            let r = unsafe { self.device.queue_submit(self.queue, &submit, fence) }
                // SAFETY: `fence` belongs to this device and was just submitted.
                .and_then(|_| unsafe { self.device.wait_for_fences(&[fence], true, u64::MAX) });
            // SAFETY: the wait above finished (or the submit failed), so the fence is not in use.
            unsafe { self.device.destroy_fence(fence, None) };
            r.ctx(format!("submitting {name}"))
        })();
        // SAFETY: the submission finished (or never started).
        unsafe { self.device.free_command_buffers(*pool, &[cmd]) };
        result
    }

    pub fn wait_idle(&self) -> Result<()> {
        // SAFETY: plain wait.
        unsafe { self.device.device_wait_idle() }.ctx("waiting for the device")
    }
}

/// The instance extensions to enable, and which of the optional ones are
/// there.
struct InstanceExtensions {
    enable: Vec<*const c_char>,
    /// VK_EXT_debug_utils (validation only): the messenger and the names.
    debug_utils: bool,
    /// VK_EXT_validation_features (validation only): synchronization validation.
    validation_features: bool,
}

impl InstanceExtensions {
    /// What `validate` and `window` need, of what the loader (and the
    /// validation layer, when validating) offers.
    fn new(
        entry: &ash::Entry,
        validate: bool,
        window: Option<WindowHandles>,
    ) -> Result<InstanceExtensions> {
        // SAFETY: plain queries on a loaded entry.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }
            .map_err(RenderError::NoDriver)?;
        let has_layer = layers
            .iter()
            .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
        if validate && !has_layer {
            return Err(RenderError::NoValidationLayer);
        }
        let available = |layer: Option<&CStr>| -> Vec<CString> {
            // SAFETY: plain query.
            unsafe { entry.enumerate_instance_extension_properties(layer) }
                .unwrap_or_default()
                .iter()
                .filter_map(|e| e.extension_name_as_c_str().ok().map(CStr::to_owned))
                .collect()
        };
        let mut instance_exts: Vec<CString> = available(None);
        if validate {
            instance_exts.extend(available(Some(VALIDATION_LAYER)));
        }
        let has_ext = |name: &CStr| instance_exts.iter().any(|e| e.as_c_str() == name);
        let debug_utils = validate && has_ext(ash::ext::debug_utils::NAME);
        let mut enable: Vec<*const c_char> = Vec::new();
        if debug_utils {
            enable.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let validation_features = validate && has_ext(ash::ext::validation_features::NAME);
        if validation_features {
            enable.push(ash::ext::validation_features::NAME.as_ptr());
        }
        if let Some(w) = window {
            let needed = ash_window::enumerate_required_extensions(w.display)
                .ctx("finding window-system extensions")?;
            enable.extend_from_slice(needed);
        }
        Ok(InstanceExtensions {
            enable,
            debug_utils,
            validation_features,
        })
    }
}

/// The Vulkan 1.3 instance, with the validation layer (synchronization
/// validation and the messenger chained, so instance creation is reported
/// too) when validating.
fn create_instance(
    entry: &ash::Entry,
    validate: bool,
    extensions: &InstanceExtensions,
    reports: &Arc<Reports>,
) -> Result<ash::Instance> {
    let app_name = c"inbetween";
    let app = vk::ApplicationInfo::default()
        .application_name(app_name)
        .engine_name(app_name)
        .api_version(vk::API_VERSION_1_3);
    let layer_ptrs = [VALIDATION_LAYER.as_ptr()];
    let sync_validation = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features =
        vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync_validation);
    // One for the instance's pNext chain (messages during instance creation
    // and destruction), one for the messenger itself: chaining sets pNext.
    let mut messenger_chain = messenger_info(reports);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_extension_names(&extensions.enable);
    if validate {
        info = info.enabled_layer_names(&layer_ptrs);
        if extensions.validation_features {
            info = info.push_next(&mut features);
        }
        if extensions.debug_utils {
            info = info.push_next(&mut messenger_chain);
        }
    }
    // SAFETY: valid create info; the instance is destroyed in Drop.
    match unsafe { entry.create_instance(&info, None) } {
        Ok(instance) => Ok(instance),
        Err(
            e @ (vk::Result::ERROR_INCOMPATIBLE_DRIVER | vk::Result::ERROR_INITIALIZATION_FAILED),
        ) => Err(RenderError::NoDriver(e)),
        Err(e) => Err(e).ctx("creating the Vulkan instance"),
    }
}

/// The logical device on `chosen`: one queue, the Vulkan 1.3 features the
/// renderer uses, and the swapchain extension when drawing to a window.
fn create_device(
    instance: &ash::Instance,
    chosen: &Candidate,
    window: bool,
) -> Result<ash::Device> {
    let priorities = [1.0f32];
    let queue_info = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(chosen.queue_family.expect("picked with a queue"))
        .queue_priorities(&priorities)];
    let mut device_exts: Vec<*const c_char> = Vec::new();
    if window {
        device_exts.push(ash::khr::swapchain::NAME.as_ptr());
    }
    // maintenance4: glslang's SPIR-V 1.6 declares compute sizes with LocalSizeId.
    let mut v13 = vk::PhysicalDeviceVulkan13Features::default()
        .dynamic_rendering(true)
        .synchronization2(true)
        .maintenance4(true);
    let device_info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queue_info)
        .enabled_extension_names(&device_exts)
        .push_next(&mut v13);
    // SAFETY: valid create info for a device enumerated from this instance.
    unsafe { instance.create_device(chosen.physical, &device_info, None) }
        .ctx(format!("creating a device on {}", chosen.name))
}

/// Cleans up a half-built context when `Context::new` fails after the
/// instance exists: the cleanup guard of the context's own start (the
/// renderer's [`super::guard::Guard`] destroys through a context, which
/// does not exist yet here).
struct Partial<'a> {
    entry: &'a ash::Entry,
    instance: &'a ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    surface: Option<(ash::khr::surface::Instance, vk::SurfaceKHR)>,
    /// The device, once made; its allocator (if any) is dropped before this.
    device: Option<ash::Device>,
}

impl Drop for Partial<'_> {
    fn drop(&mut self) {
        let _ = self.entry;
        // SAFETY: these objects were made from this instance and nothing uses them now; the
        // device has no children left (the allocator went first).
        unsafe {
            if let Some(device) = self.device.take() {
                device.destroy_device(None);
            }
            if let Some((loader, s)) = self.surface.take() {
                loader.destroy_surface(s, None);
            }
            if let Some((utils, m)) = self.debug.take() {
                utils.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: destroying in reverse order of creation, after the device is idle;
        // every other render object was destroyed by its owner before this.
        unsafe {
            let _ = self.device.device_wait_idle();
            let pool = *self.once_pool.get_mut().unwrap_or_else(|e| e.into_inner());
            self.device.destroy_command_pool(pool, None);
            let allocator = ManuallyDrop::take(&mut self.allocator);
            match Arc::try_unwrap(allocator) {
                Ok(mutex) => {
                    let allocator = mutex.into_inner().unwrap_or_else(|e| e.into_inner());
                    let report = allocator.generate_report();
                    for a in &report.allocations {
                        eprintln!(
                            "gpu-allocator: leaked allocation `{}` ({} bytes)",
                            a.name, a.size
                        );
                    }
                    self.reports
                        .leaked_allocations
                        .fetch_add(report.allocations.len() as u32, Ordering::SeqCst);
                    drop(allocator);
                }
                Err(shared) => {
                    // Someone still holds the allocator: it must not outlive the
                    // device, so leak it rather than free memory of a dead device.
                    eprintln!("gpu-allocator: still shared at shutdown; leaking it");
                    self.reports
                        .leaked_allocations
                        .fetch_add(1, Ordering::SeqCst);
                    std::mem::forget(shared);
                }
            }
            self.device.destroy_device(None);
            if let Some((loader, s)) = self.surface.take() {
                loader.destroy_surface(s, None);
            }
            if let Some((utils, m)) = self.debug.take() {
                utils.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
