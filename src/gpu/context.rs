//! Instance, physical-device choice, logical device, queue, allocator and the validation
//! messenger. Built headless; a surface extension list can be passed in so that the viewer
//! adds a swapchain without restructuring.

use anyhow::{bail, Context as _, Result};
use ash::vk;
use super::device::{self, CommandBuffer, CommandPool, DeviceShared, InstanceOwner, Owned};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr, CString};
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
    /// The device's function table (the shared owner below destroys it).
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub device_name: String,
    pub properties: vk::PhysicalDeviceProperties,
    /// The largest single allocation the device allows (maintenance3).
    pub max_allocation_size: u64,
    /// Size of the largest device-local memory heap.
    pub device_local_heap: u64,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    pub wide_lines: bool,
    pub line_width_range: [f32; 2],
    pub validation: Arc<ValidationCounts>,
    /// Owns the device, the allocator and (through it) the instance; every object holds it.
    pub shared: Arc<DeviceShared>,
    pub command_pool: Arc<CommandPool>,
    /// Nearest-filter, clamp-to-edge sampler for integer and exact lookups.
    nearest: Owned<vk::Sampler>,
    /// Queue submission must not happen on two threads at once.
    queue_lock: Mutex<()>,
}

unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: `user` is the `ValidationCounts` the instance owner keeps alive for as long as
    // the messenger exists; `data` and its message are valid for this call (the layer's rules).
    let counts = unsafe { &*(user as *const ValidationCounts) };
    // SAFETY: as above: `data` is null or points to the layer's callback data for this call.
    let message = unsafe {
        if data.is_null() || (*data).p_message.is_null() {
            String::from("(no message)")
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
        }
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

/// Whether compute shaders may use the subgroup operations the shaders declare.
fn subgroup_support_suffices(subgroup: &vk::PhysicalDeviceSubgroupProperties) -> bool {
    let wanted = vk::SubgroupFeatureFlags::BASIC | vk::SubgroupFeatureFlags::VOTE | vk::SubgroupFeatureFlags::ARITHMETIC | vk::SubgroupFeatureFlags::BALLOT;
    subgroup.supported_stages.contains(vk::ShaderStageFlags::COMPUTE) && subgroup.supported_operations.contains(wanted)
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
        // SAFETY: loading the system's Vulkan loader; no other thread is loading it.
        let entry = unsafe { ash::Entry::load() }
            .map_err(|e| NoDeviceError(format!("cannot load the Vulkan loader ({e}); {INSTALL_HINT}")))?;

        // SAFETY: plain queries on a loaded entry.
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
            .user_data(device::messenger_user_data(&validation));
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
        // SAFETY: the create info and everything it points to live until the call returns.
        let raw_instance = unsafe { entry.create_instance(&instance_info, None) }
            .map_err(|e| NoDeviceError(format!("cannot create a Vulkan 1.3 instance ({e}); {INSTALL_HINT}")))?;
        // From here on the owner destroys the instance (and the messenger) on any early return.
        let mut owner = InstanceOwner { entry: entry.clone(), raw: raw_instance, debug: None, validation: validation.clone() };
        if options.validate {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &owner.raw);
            // SAFETY: a valid create info without pNext; the user data outlives the messenger.
            let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info, None)? };
            owner.debug = Some((loader, messenger));
        }
        let instance = owner.raw.clone();

        let (physical_device, queue_family, properties) = Self::choose_device(&instance, options)?;
        let device_name = properties.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        // SAFETY: queries on a physical device of this instance.
        let supported = unsafe { instance.get_physical_device_features(physical_device) };
        let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
        let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut maintenance3);
        // SAFETY: as above; the chain lives across the call.
        unsafe { instance.get_physical_device_properties2(physical_device, &mut properties2) };
        let max_allocation_size = maintenance3.max_memory_allocation_size;
        // SAFETY: as above.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical_device) };
        let device_local_heap = memory.memory_heaps[..memory.memory_heap_count as usize]
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);

        let core = vk::PhysicalDeviceFeatures::default()
            .wide_lines(supported.wide_lines == vk::TRUE)
            .fragment_stores_and_atomics(supported.fragment_stores_and_atomics == vk::TRUE)
            .vertex_pipeline_stores_and_atomics(supported.vertex_pipeline_stores_and_atomics == vk::TRUE)
            .shader_storage_image_extended_formats(supported.shader_storage_image_extended_formats == vk::TRUE);
        let mut features12 = vk::PhysicalDeviceVulkan12Features::default().host_query_reset(true);
        // maintenance4: shaderc emits LocalSizeId for Vulkan 1.3, which needs it to validate.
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
        // SAFETY: the create info's chain lives across the call; the physical device is this instance's.
        let raw_device = unsafe { instance.create_device(physical_device, &device_info, None) }
            .with_context(|| format!("cannot create a logical device on {device_name}"))?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: raw_device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { raw_device.destroy_device(None) };
                bail!("cannot create the memory allocator: {e}");
            }
        };
        // SAFETY: queue 0 of the family the device was created with.
        let queue = unsafe { raw_device.get_device_queue(queue_family, 0) };
        let shared = Arc::new(DeviceShared::new(raw_device.clone(), allocator, Arc::new(owner)));
        let command_pool = CommandPool::new(&shared, queue_family)?;
        let edge = vk::SamplerAddressMode::CLAMP_TO_EDGE;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .address_mode_u(edge)
            .address_mode_v(edge)
            .address_mode_w(edge);
        // SAFETY: a valid create info.
        let nearest = Owned::create(&shared, "the nearest sampler", |d| unsafe { d.create_sampler(&sampler_info, None) })?;
        log::info!("using {device_name} ({:?})", properties.device_type);
        Ok(GpuContext {
            entry,
            instance,
            physical_device,
            device: raw_device,
            queue,
            queue_family,
            device_name,
            max_allocation_size,
            device_local_heap,
            timestamp_period: properties.limits.timestamp_period,
            wide_lines: supported.wide_lines == vk::TRUE,
            line_width_range: properties.limits.line_width_range,
            properties,
            validation,
            shared,
            command_pool,
            nearest,
            queue_lock: Mutex::new(()),
        })
    }

    fn choose_device(
        instance: &ash::Instance,
        options: &ContextOptions,
    ) -> Result<(vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> {
        // SAFETY: queries on a live instance and the physical devices it returns.
        let devices = unsafe { instance.enumerate_physical_devices()? };
        let mut candidates = Vec::new();
        let mut names = Vec::new();
        for device in devices {
            // SAFETY: as above.
            let props = unsafe { instance.get_physical_device_properties(device) };
            let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
            names.push(name.clone());
            if props.api_version < vk::API_VERSION_1_3 {
                log::info!("skipping {name}: Vulkan 1.3 is required");
                continue;
            }
            // The compute rasterizer reserves linked-list nodes per subgroup (strands/rasterize.comp).
            let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
            let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut subgroup);
            // SAFETY: as above; the chain lives across the call.
            unsafe { instance.get_physical_device_properties2(device, &mut properties2) };
            if !subgroup_support_suffices(&subgroup) {
                log::info!("skipping {name}: subgroup vote, arithmetic and ballot operations in compute shaders are required");
                continue;
            }
            // SAFETY: as above.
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
                    "no Vulkan 1.3 device with graphics, compute, timestamps and compute subgroup operations among: {}; {INSTALL_HINT}",
                    names.join(", ")
                ))
                .into()),
            },
        }
    }

    /// Record and submit a one-off command buffer, then wait for it.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let cmd = self.begin_commands()?;
        record(cmd.raw());
        self.end_and_wait(&cmd)
    }

    /// A command buffer and fence to record and submit with again and again (a renderer's
    /// frames): no per-frame object creation.
    pub fn submitter(&self) -> Result<Submitter> {
        Ok(Submitter { cmd: CommandBuffer::allocate(&self.command_pool)?, fence: self.fence()?, recording: false })
    }

    /// A command buffer from the context's pool, begun for one submission.
    pub fn begin_commands(&self) -> Result<CommandBuffer> {
        let cmd = CommandBuffer::allocate(&self.command_pool)?;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: a freshly allocated buffer in the initial state.
        unsafe { self.device.begin_command_buffer(cmd.raw(), &begin)? };
        Ok(cmd)
    }

    /// End a recorded command buffer, submit it and block until the GPU finished it.
    pub fn end_and_wait(&self, cmd: &CommandBuffer) -> Result<()> {
        // SAFETY: `cmd` is in the recording state (begun by `begin_commands`).
        unsafe { self.device.end_command_buffer(cmd.raw())? };
        let fence = self.fence()?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd.raw())];
        let submit = vk::SubmitInfo2::default().command_buffer_infos(&cmds);
        self.submit(&[submit], fence.raw()).context("GPU submission failed")?;
        // SAFETY: the fence belongs to this device and was just submitted.
        unsafe { self.device.wait_for_fences(&[fence.raw()], true, u64::MAX) }.context("waiting for the GPU failed")?;
        Ok(())
    }

    /// Submit to the queue (under the queue's lock).
    pub fn submit(&self, submits: &[vk::SubmitInfo2], fence: vk::Fence) -> Result<()> {
        let _guard = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the queue is externally synchronised by the lock; the caller keeps the
        // command buffers and semaphores alive until the fence signals.
        unsafe { self.device.queue_submit2(self.queue, submits, fence)? };
        Ok(())
    }

    /// Run `f` with the queue's lock held (presentation, a library's own submissions).
    pub fn with_queue<R>(&self, f: impl FnOnce(vk::Queue) -> R) -> R {
        let _guard = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        f(self.queue)
    }

    pub fn fence(&self) -> Result<Owned<vk::Fence>> {
        // SAFETY: a valid create info.
        Owned::create(&self.shared, "a fence", |d| unsafe { d.create_fence(&vk::FenceCreateInfo::default(), None) })
    }

    pub fn nearest_sampler(&self) -> vk::Sampler {
        self.nearest.raw()
    }

    pub fn validation_errors(&self) -> u32 {
        self.validation.errors()
    }

    /// Test hook: the `n`-th GPU object creation or allocation from now fails (None: none).
    pub fn fail_at(&self, n: Option<u64>) {
        self.shared.fail_at(n);
    }

    /// GPU objects and allocations made since the context was created.
    pub fn creations(&self) -> u64 {
        self.shared.creations()
    }

    /// GPU objects and allocations alive now (the context's own included).
    pub fn live_objects(&self) -> i64 {
        self.shared.live_objects()
    }

    /// Bytes of GPU memory the live allocations asked for.
    pub fn allocated_bytes(&self) -> u64 {
        self.shared.allocated_bytes()
    }

    /// Allocations the memory allocator holds (its own report).
    pub fn allocations(&self) -> usize {
        self.shared.allocations()
    }

    /// Wait until the GPU is idle (before replacing resources it may be using).
    pub fn wait_idle(&self) -> Result<()> {
        let _guard = self.queue_lock.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the queue lock keeps submissions out while waiting.
        unsafe { self.device.device_wait_idle()? };
        Ok(())
    }
}

/// One reusable command buffer and its fence: `begin`, record, `end_and_wait`, repeat.
pub struct Submitter {
    cmd: CommandBuffer,
    fence: Owned<vk::Fence>,
    recording: bool,
}

impl Submitter {
    /// The command buffer, reset and begun if it is not recording already.
    pub fn begin(&mut self, ctx: &GpuContext) -> Result<vk::CommandBuffer> {
        if !self.recording {
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: the last submission of this buffer was waited on (`end_and_wait`), so it
            // is not pending; the pool allows resetting single buffers.
            unsafe {
                ctx.device.reset_command_buffer(self.cmd.raw(), vk::CommandBufferResetFlags::empty())?;
                ctx.device.begin_command_buffer(self.cmd.raw(), &begin)?;
            }
            self.recording = true;
        }
        Ok(self.cmd.raw())
    }

    pub fn is_recording(&self) -> bool {
        self.recording
    }

    /// Submit what was recorded since `begin` and wait for it.
    pub fn end_and_wait(&mut self, ctx: &GpuContext) -> Result<()> {
        if !self.recording {
            return Ok(());
        }
        self.recording = false;
        let cmd = self.cmd.raw();
        let fence = self.fence.raw();
        // SAFETY: `cmd` is recording; the fence is unsignalled (reset after each wait).
        unsafe { ctx.device.end_command_buffer(cmd)? };
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        ctx.submit(&[vk::SubmitInfo2::default().command_buffer_infos(&cmds)], fence).context("GPU submission failed")?;
        // SAFETY: the fence was just submitted; reset once signalled for the next submission.
        unsafe {
            ctx.device.wait_for_fences(&[fence], true, u64::MAX).context("waiting for the GPU failed")?;
            ctx.device.reset_fences(&[fence])?;
        }
        Ok(())
    }

    /// Drop what was recorded (a frame abandoned by an error).
    pub fn abandon(&mut self) {
        self.recording = false;
    }
}

impl Drop for GpuContext {
    fn drop(&mut self) {
        // The shared owner destroys the device once the last object is gone; here only wait,
        // so that the pool and sampler dropped with this context are no longer in use.
        let _ = self.wait_idle();
    }
}
