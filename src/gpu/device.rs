//! The logical device as a shared owner. Every Vulkan object and allocation holds an `Arc`
//! of it, so the device, the allocator and the instance are destroyed only after the last
//! object made from them, whatever order the owners drop in, and whatever `?` returned early.
//!
//! It also counts live objects and allocated bytes (tests assert that a failed construction
//! leaves both where they were) and carries the failure-injection hook: `fail_at(n)` makes
//! the n-th object creation or allocation from now return an error.

use anyhow::{anyhow, Result};
use ash::vk;
use gpu_allocator::vulkan::Allocator;
use std::ffi::c_void;
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicI64, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use super::context::ValidationCounts;

/// The instance and its debug messenger; destroyed when the last device user is gone.
pub struct InstanceOwner {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    pub debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// The messenger's user data points here; kept alive as long as the messenger.
    pub validation: Arc<ValidationCounts>,
}

impl Drop for InstanceOwner {
    fn drop(&mut self) {
        // SAFETY: every device and surface made from this instance holds an Arc of its owner
        // (directly or through `DeviceShared`), so nothing made from it outlives this call.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// Failure injection for tests: the creation numbered `fail_at` (counting from the call
/// that armed it) returns an error instead of creating anything.
#[derive(Default)]
struct Faults {
    /// Creations left before the injected failure; negative when disarmed.
    countdown: AtomicI64,
    /// Creations since the context was made.
    created: AtomicU64,
}

/// An error made by the failure-injection hook (tests look for it).
#[derive(Debug, thiserror::Error)]
#[error("injected failure at GPU creation #{index} ({what})")]
pub struct InjectedFailure {
    pub index: u64,
    pub what: String,
}

pub struct DeviceShared {
    pub raw: ash::Device,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// Live objects and allocations made through this device (for leak tests).
    live: AtomicI64,
    /// Bytes of memory the live allocations asked for.
    bytes: AtomicU64,
    faults: Faults,
    /// Test hook: the most bytes one pool of nodes may take (u64::MAX: the device's limits).
    pool_cap_bytes: AtomicU64,
    /// Dropped after the device.
    pub instance: Arc<InstanceOwner>,
}

impl DeviceShared {
    pub fn new(raw: ash::Device, allocator: Allocator, instance: Arc<InstanceOwner>) -> DeviceShared {
        let faults = Faults::default();
        faults.countdown.store(-1, Ordering::Relaxed);
        DeviceShared { raw, allocator: ManuallyDrop::new(Mutex::new(allocator)), live: AtomicI64::new(0), bytes: AtomicU64::new(0), faults, pool_cap_bytes: AtomicU64::new(u64::MAX), instance }
    }

    /// Count one creation; fails if the injection hook says this one must.
    pub fn check_creation(&self, what: &str) -> Result<()> {
        let index = self.faults.created.fetch_add(1, Ordering::Relaxed);
        let left = self.faults.countdown.load(Ordering::Relaxed);
        if left >= 0 {
            self.faults.countdown.store(left - 1, Ordering::Relaxed);
            if left == 0 {
                return Err(InjectedFailure { index, what: what.to_string() }.into());
            }
        }
        Ok(())
    }

    /// Arm the hook: the `n`-th creation from now (0 = the next one) fails. None disarms it.
    pub fn fail_at(&self, n: Option<u64>) {
        self.faults.countdown.store(n.map_or(-1, |n| n as i64), Ordering::Relaxed);
    }

    /// Test hook: pretend the device holds at most `bytes` of linked-list nodes (None: its own
    /// limits), so that tests reach the tiled path on a small view.
    pub fn cap_pool_bytes(&self, bytes: Option<u64>) {
        self.pool_cap_bytes.store(bytes.unwrap_or(u64::MAX), Ordering::Relaxed);
    }

    pub fn pool_cap_bytes(&self) -> u64 {
        self.pool_cap_bytes.load(Ordering::Relaxed)
    }

    /// Creations (objects and allocations) since the context was made.
    pub fn creations(&self) -> u64 {
        self.faults.created.load(Ordering::Relaxed)
    }

    pub fn live_objects(&self) -> i64 {
        self.live.load(Ordering::Relaxed)
    }

    pub(crate) fn object_created(&self) {
        self.live.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn object_destroyed(&self) {
        self.live.fetch_sub(1, Ordering::Relaxed);
    }

    pub fn allocator(&self) -> std::sync::MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Bytes the live allocations asked for (their memory requirements; the allocator's own
    /// padding and blocks not included).
    pub fn allocated_bytes(&self) -> u64 {
        self.bytes.load(Ordering::Relaxed)
    }

    /// Allocations the allocator holds now (its own report).
    pub fn allocations(&self) -> usize {
        self.allocator().generate_report().allocations.len()
    }

    pub(crate) fn memory_allocated(&self, bytes: u64) {
        self.bytes.fetch_add(bytes, Ordering::Relaxed);
        self.object_created();
    }

    pub(crate) fn memory_freed(&self, bytes: u64) {
        self.bytes.fetch_sub(bytes, Ordering::Relaxed);
        self.object_destroyed();
    }
}

impl Drop for DeviceShared {
    fn drop(&mut self) {
        // SAFETY: this runs when the last Arc is gone, so no object made from the device is
        // alive and none is in use on the GPU (owners wait for the device before dropping).
        unsafe {
            let _ = self.raw.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}

/// A Vulkan handle that its owner destroys with the device it came from.
pub trait DeviceObject: Copy {
    /// # Safety
    /// `self` was created from `device`, is not in use by the GPU, and is destroyed once.
    unsafe fn destroy(self, device: &ash::Device);
}

macro_rules! device_objects {
    ($($ty:ty => $destroy:ident),* $(,)?) => {
        $(impl DeviceObject for $ty {
            unsafe fn destroy(self, device: &ash::Device) {
                // SAFETY: the trait's contract.
                unsafe { device.$destroy(self, None) }
            }
        })*
    };
}

device_objects! {
    vk::Pipeline => destroy_pipeline,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::Sampler => destroy_sampler,
    vk::QueryPool => destroy_query_pool,
    vk::CommandPool => destroy_command_pool,
    vk::Fence => destroy_fence,
    vk::Semaphore => destroy_semaphore,
    vk::ShaderModule => destroy_shader_module,
    vk::ImageView => destroy_image_view,
    vk::BufferView => destroy_buffer_view,
}

/// One Vulkan object and the device that destroys it when this is dropped.
pub struct Owned<T: DeviceObject> {
    raw: T,
    device: Arc<DeviceShared>,
}

impl<T: DeviceObject> Owned<T> {
    /// Create through `make`, after the failure-injection check; `what` names it in errors.
    pub fn create(device: &Arc<DeviceShared>, what: &str, make: impl FnOnce(&ash::Device) -> ash::prelude::VkResult<T>) -> Result<Owned<T>> {
        device.check_creation(what)?;
        let raw = make(&device.raw).map_err(|e| anyhow!("cannot create {what}: {e}"))?;
        device.object_created();
        Ok(Owned { raw, device: device.clone() })
    }

    /// Take ownership of a handle created elsewhere from `device`.
    pub fn adopt(device: &Arc<DeviceShared>, raw: T) -> Owned<T> {
        device.object_created();
        Owned { raw, device: device.clone() }
    }

    pub fn raw(&self) -> T {
        self.raw
    }
}

impl<T: DeviceObject> Drop for Owned<T> {
    fn drop(&mut self) {
        // SAFETY: `raw` came from this device and this is its only owner; owners wait for
        // the GPU to be done with their objects before dropping them.
        unsafe { self.raw.destroy(&self.device.raw) };
        self.device.object_destroyed();
    }
}

/// A command pool with the lock Vulkan asks for: allocating and freeing from one pool must
/// not happen on two threads at once.
pub struct CommandPool {
    raw: Owned<vk::CommandPool>,
    lock: Mutex<()>,
}

impl CommandPool {
    pub fn new(device: &Arc<DeviceShared>, queue_family: u32) -> Result<Arc<CommandPool>> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create info for this device.
        let raw = Owned::create(device, "the command pool", |d| unsafe { d.create_command_pool(&info, None) })?;
        Ok(Arc::new(CommandPool { raw, lock: Mutex::new(()) }))
    }

    pub fn raw(&self) -> vk::CommandPool {
        self.raw.raw()
    }

    /// Run `f` with the pool's lock held (e.g. for a library that records from the pool).
    pub fn with_lock<R>(&self, f: impl FnOnce(vk::CommandPool) -> R) -> R {
        let _guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        f(self.raw())
    }
}

/// A primary command buffer, freed into its pool when dropped (the pool lives as long).
pub struct CommandBuffer {
    raw: vk::CommandBuffer,
    pool: Arc<CommandPool>,
}

impl CommandBuffer {
    pub fn allocate(pool: &Arc<CommandPool>) -> Result<CommandBuffer> {
        let device = &pool.raw.device;
        device.check_creation("a command buffer")?;
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool.raw())
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used under its lock.
        let raw = pool
            .with_lock(|_| unsafe { device.raw.allocate_command_buffers(&info) })
            .map_err(|e| anyhow!("cannot allocate a command buffer: {e}"))?[0];
        device.object_created();
        Ok(CommandBuffer { raw, pool: pool.clone() })
    }

    pub fn raw(&self) -> vk::CommandBuffer {
        self.raw
    }
}

impl Drop for CommandBuffer {
    fn drop(&mut self) {
        let device = &self.pool.raw.device;
        // SAFETY: allocated from this pool, which is still alive (we hold it); the owner
        // waited for every submission of this buffer before dropping it.
        self.pool.with_lock(|pool| unsafe { device.raw.free_command_buffers(pool, &[self.raw]) });
        device.object_destroyed();
    }
}

/// The user data pointer the validation messenger is given.
pub fn messenger_user_data(validation: &Arc<ValidationCounts>) -> *mut c_void {
    Arc::as_ptr(validation) as *mut c_void
}
