//! Instance, physical-device choice, logical device, queue, allocator and the validation
//! messenger. Built headless; a surface extension list can be passed in so that the viewer
//! adds a swapchain without restructuring.

use anyhow::{anyhow, bail, Context as _, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to build a context.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Pick the first device whose name contains this (case-insensitive).
    pub gpu: Option<String>,
    /// Enable the Khronos validation layer (with synchronization validation).
    pub validate: bool,
    /// Extra instance extensions (a window system's surface extensions).
    pub instance_extensions: Vec<CString>,
    /// Extra device extensions (the swapchain, for the viewer).
    pub device_extensions: Vec<CString>,
}

impl ContextOptions {
    /// Validation on when asked for, or when `VKHR_VALIDATE=1` is in the environment.
    pub fn with_env(mut self) -> Self {
        if std::env::var("VKHR_VALIDATE").map(|v| v == "1" || v.eq_ignore_ascii_case("on")).unwrap_or(false) {
            self.validate = true;
        }
        self
    }
}

/// Counts of validation-layer messages; errors fail tests.
#[derive(Default, Debug)]
pub struct ValidationCounts {
    pub errors: AtomicU32,
    pub warnings: AtomicU32,
    pub first_messages: Mutex<Vec<String>>,
}

impl ValidationCounts {
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::Relaxed)
    }
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::Relaxed)
    }
    pub fn messages(&self) -> Vec<String> {
        self.first_messages.lock().unwrap().clone()
    }
}

/// Failure to find a usable Vulkan device: exit code 1 with install advice.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct NoDeviceError(pub String);

/// A wrong `--gpu` choice: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct GpuChoiceError(pub String);

const INSTALL_HINT: &str = "install a Vulkan driver, e.g. Mesa's lavapipe: \
     sudo apt-get install libvulkan1 mesa-vulkan-drivers";

pub struct GpuContext {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    pub physical_device: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub device_name: String,
    pub properties: vk::PhysicalDeviceProperties,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    pub wide_lines: bool,
    pub line_width_range: [f32; 2],
    pub validation: Arc<ValidationCounts>,
    pub allocator: ManuallyDrop<Mutex<Allocator>>,
    pub command_pool: vk::CommandPool,
    /// Nearest-filter, clamp-to-edge sampler for integer and exact lookups.
    pub nearest_sampler: vk::Sampler,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
}

unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let counts = &*(user as *const ValidationCounts);
    let message = if data.is_null() || (*data).p_message.is_null() {
        String::from("(no message)")
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        counts.errors.fetch_add(1, Ordering::Relaxed);
        log::error!("validation: {message}");
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        counts.warnings.fetch_add(1, Ordering::Relaxed);
        log::warn!("validation: {message}");
    } else {
        return vk::FALSE;
    }
    let mut first = counts.first_messages.lock().unwrap_or_else(|e| e.into_inner());
    if first.len() < 16 {
        first.push(message);
    }
    vk::FALSE
}

fn device_rank(kind: vk::PhysicalDeviceType) -> u32 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

impl GpuContext {
    pub fn new(options: &ContextOptions) -> Result<Self> {
        let entry = unsafe { ash::Entry::load() }
            .map_err(|e| NoDeviceError(format!("cannot load the Vulkan loader ({e}); {INSTALL_HINT}")))?;

        let layers_available = unsafe { entry.enumerate_instance_layer_properties()? };
        let has_layer = layers_available
            .iter()
            .any(|l| l.layer_name_as_c_str().map(|n| n == VALIDATION_LAYER).unwrap_or(false));
        if options.validate && !has_layer {
            bail!(
                "validation was requested but {} is not installed (sudo apt-get install vulkan-validationlayers)",
                VALIDATION_LAYER.to_string_lossy()
            );
        }

        let app_name = c"vkhr";
        let app_info = vk::ApplicationInfo::default()
            .application_name(app_name)
            .engine_name(app_name)
            .api_version(vk::API_VERSION_1_3);
        let mut extensions: Vec<*const i8> = options.instance_extensions.iter().map(|e| e.as_ptr()).collect();
        let mut layers = Vec::new();
        if options.validate {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
            layers.push(VALIDATION_LAYER.as_ptr());
        }
        let validation = Arc::new(ValidationCounts::default());
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::ERROR | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(on_validation_message))
            .user_data(Arc::as_ptr(&validation) as *mut c_void);
        // A copy for the instance's pNext chain: chaining links it to `features`, and the
        // messenger created later must have no pNext.
        let mut instance_messenger = messenger_info;
        let mut instance_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_extension_names(&extensions)
            .enabled_layer_names(&layers);
        if options.validate {
            // Chained here too so that instance creation itself is validated.
            instance_info = instance_info.push_next(&mut features).push_next(&mut instance_messenger);
        }
        let instance = unsafe { entry.create_instance(&instance_info, None) }
            .map_err(|e| NoDeviceError(format!("cannot create a Vulkan 1.3 instance ({e}); {INSTALL_HINT}")))?;

        let debug = if options.validate {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info, None)? };
            Some((loader, messenger))
        } else {
            None
        };

        let (physical_device, queue_family, properties) = match Self::choose_device(&instance, options) {
            Ok(choice) => choice,
            Err(e) => {
                unsafe {
                    if let Some((loader, messenger)) = &debug {
                        loader.destroy_debug_utils_messenger(*messenger, None);
                    }
                    instance.destroy_instance(None);
                }
                return Err(e);
            }
        };
        let device_name = properties.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        let supported = unsafe { instance.get_physical_device_features(physical_device) };

        let core = vk::PhysicalDeviceFeatures::default()
            .wide_lines(supported.wide_lines == vk::TRUE)
            .fragment_stores_and_atomics(supported.fragment_stores_and_atomics == vk::TRUE)
            .vertex_pipeline_stores_and_atomics(supported.vertex_pipeline_stores_and_atomics == vk::TRUE)
            .shader_storage_image_extended_formats(supported.shader_storage_image_extended_formats == vk::TRUE);
        let mut features12 = vk::PhysicalDeviceVulkan12Features::default().host_query_reset(true);
        // maintenance4 lets shaderc's LocalSizeId output validate (TOOLCHAIN.md).
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true)
            .maintenance4(true);
        let priorities = [1.0f32];
        let queue_infos = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let device_extensions: Vec<*const i8> = options.device_extensions.iter().map(|e| e.as_ptr()).collect();
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_extension_names(&device_extensions)
            .enabled_features(&core)
            .push_next(&mut features12)
            .push_next(&mut features13);
        let device = unsafe { instance.create_device(physical_device, &device_info, None) }
            .with_context(|| format!("cannot create a logical device on {device_name}"))?;
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| anyhow!("cannot create the memory allocator: {e}"))?;

        let command_pool = unsafe {
            device.create_command_pool(
                &vk::CommandPoolCreateInfo::default()
                    .queue_family_index(queue_family)
                    .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                None,
            )?
        };

        let nearest_sampler = unsafe {
            let edge = vk::SamplerAddressMode::CLAMP_TO_EDGE;
            device.create_sampler(
                &vk::SamplerCreateInfo::default()
                    .mag_filter(vk::Filter::NEAREST)
                    .min_filter(vk::Filter::NEAREST)
                    .address_mode_u(edge)
                    .address_mode_v(edge)
                    .address_mode_w(edge),
                None,
            )?
        };
        log::info!("using {device_name} ({:?})", properties.device_type);
        Ok(GpuContext {
            entry,
            instance,
            physical_device,
            device,
            queue,
            queue_family,
            device_name,
            timestamp_period: properties.limits.timestamp_period,
            wide_lines: supported.wide_lines == vk::TRUE,
            line_width_range: properties.limits.line_width_range,
            properties,
            validation,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            command_pool,
            nearest_sampler,
            debug,
        })
    }

    fn choose_device(
        instance: &ash::Instance,
        options: &ContextOptions,
    ) -> Result<(vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> {
        let devices = unsafe { instance.enumerate_physical_devices()? };
        let mut candidates = Vec::new();
        let mut names = Vec::new();
        for device in devices {
            let props = unsafe { instance.get_physical_device_properties(device) };
            let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
            names.push(name.clone());
            if props.api_version < vk::API_VERSION_1_3 {
                log::info!("skipping {name}: Vulkan 1.3 is required");
                continue;
            }
            let families = unsafe { instance.get_physical_device_queue_family_properties(device) };
            let wanted = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
            let Some(family) = families.iter().position(|f| f.queue_flags.contains(wanted) && f.timestamp_valid_bits > 0)
            else {
                continue;
            };
            if let Some(want) = &options.gpu {
                if !name.to_lowercase().contains(&want.to_lowercase()) {
                    continue;
                }
            }
            candidates.push((device_rank(props.device_type), device, family as u32, props));
        }
        candidates.sort_by_key(|c| c.0);
        match candidates.into_iter().next() {
            Some((_, device, family, props)) => Ok((device, family, props)),
            None if names.is_empty() => Err(NoDeviceError(format!("no Vulkan device found; {INSTALL_HINT}")).into()),
            None => match &options.gpu {
                Some(want) => Err(GpuChoiceError(format!(
                    "--gpu {want:?} matches no usable Vulkan 1.3 device (available: {})",
                    names.join(", ")
                ))
                .into()),
                None => Err(NoDeviceError(format!(
                    "no Vulkan 1.3 device with graphics, compute and timestamps among: {}; {INSTALL_HINT}",
                    names.join(", ")
                ))
                .into()),
            },
        }
    }

    /// Record and submit a one-off command buffer, then wait for it.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let cmd = self.allocate_command_buffer()?;
        unsafe {
            self.device.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )?;
            record(cmd);
            self.device.end_command_buffer(cmd)?;
        }
        let result = self.submit_wait(cmd);
        unsafe { self.device.free_command_buffers(self.command_pool, &[cmd]) };
        result
    }

    pub fn allocate_command_buffer(&self) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        Ok(unsafe { self.device.allocate_command_buffers(&info)?[0] })
    }

    /// Submit a recorded command buffer and block until the GPU finished it.
    pub fn submit_wait(&self, cmd: vk::CommandBuffer) -> Result<()> {
        unsafe {
            let fence = self.device.create_fence(&vk::FenceCreateInfo::default(), None)?;
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = vk::SubmitInfo2::default().command_buffer_infos(&cmds);
            let result = self
                .device
                .queue_submit2(self.queue, &[submit], fence)
                .and_then(|_| self.device.wait_for_fences(&[fence], true, u64::MAX));
            self.device.destroy_fence(fence, None);
            result.context("GPU submission failed")?;
        }
        Ok(())
    }

    pub fn validation_errors(&self) -> u32 {
        self.validation.errors()
    }
}

impl Drop for GpuContext {
    fn drop(&mut self) {
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_sampler(self.nearest_sampler, None);
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
