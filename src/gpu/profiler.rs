//! GPU timestamps per named pass. Each pass writes a begin/end pair; results are read
//! after the frame's fence, so nothing waits mid-frame.

use super::GpuContext;
use anyhow::Result;
use ash::vk;

pub struct Profiler {
    pool: vk::QueryPool,
    capacity: u32,
    names: Vec<&'static str>,
    open: Option<u32>,
}

impl Profiler {
    pub fn new(ctx: &GpuContext, max_passes: u32) -> Result<Profiler> {
        let capacity = max_passes * 2;
        let pool = unsafe {
            ctx.device.create_query_pool(
                &vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity),
                None,
            )?
        };
        unsafe { ctx.device.reset_query_pool(pool, 0, capacity) };
        Ok(Profiler { pool, capacity, names: Vec::new(), open: None })
    }

    /// Forget the last frame's passes (host reset, so no command buffer is needed).
    pub fn begin_frame(&mut self, ctx: &GpuContext) {
        unsafe { ctx.device.reset_query_pool(self.pool, 0, self.capacity) };
        self.names.clear();
        self.open = None;
    }

    pub fn begin(&mut self, ctx: &GpuContext, cmd: vk::CommandBuffer, name: &'static str) {
        let index = self.names.len() as u32;
        assert!(index * 2 + 1 < self.capacity, "profiler: more passes than the pool holds");
        self.names.push(name);
        self.open = Some(index);
        unsafe {
            ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, self.pool, index * 2);
        }
    }

    pub fn end(&mut self, ctx: &GpuContext, cmd: vk::CommandBuffer) {
        let index = self.open.take().expect("profiler: end without begin");
        unsafe {
            ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, self.pool, index * 2 + 1);
        }
    }

    /// (pass, milliseconds) in recording order; call after the frame completed.
    pub fn results(&self, ctx: &GpuContext) -> Result<Vec<(&'static str, f64)>> {
        if self.names.is_empty() {
            return Ok(Vec::new());
        }
        let mut ticks = vec![0u64; self.names.len() * 2];
        unsafe {
            ctx.device.get_query_pool_results(
                self.pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )?;
        }
        let ms_per_tick = ctx.timestamp_period as f64 / 1e6;
        Ok(self
            .names
            .iter()
            .enumerate()
            .map(|(i, &name)| (name, ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * ms_per_tick))
            .collect())
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        unsafe { ctx.device.destroy_query_pool(self.pool, None) };
    }
}
