//! GPU timestamps per named pass. Each pass writes a begin/end pair; results are read
//! after the frame's fence, so nothing waits mid-frame.

use super::device::Owned;
use super::GpuContext;
use anyhow::Result;
use ash::vk;

pub struct Profiler {
    pool: Owned<vk::QueryPool>,
    capacity: u32,
    names: Vec<&'static str>,
    open: Option<u32>,
}

impl Profiler {
    pub fn new(ctx: &GpuContext, max_passes: u32) -> Result<Profiler> {
        let capacity = max_passes * 2;
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity);
        // SAFETY: a valid create info.
        let pool = Owned::create(&ctx.shared, "the timestamp query pool", |d| unsafe { d.create_query_pool(&info, None) })?;
        // SAFETY: host reset (hostQueryReset is enabled) of a pool no submission uses yet.
        unsafe { ctx.device.reset_query_pool(pool.raw(), 0, capacity) };
        Ok(Profiler { pool, capacity, names: Vec::new(), open: None })
    }

    /// Passes a frame may time.
    pub fn max_passes(&self) -> u32 {
        self.capacity / 2
    }

    /// Forget the last frame's passes (host reset, so no command buffer is needed).
    pub fn begin_frame(&mut self, ctx: &GpuContext) {
        // SAFETY: the previous frame's submissions were waited on, so no query is pending.
        unsafe { ctx.device.reset_query_pool(self.pool.raw(), 0, self.capacity) };
        self.names.clear();
        self.open = None;
    }

    pub fn begin(&mut self, ctx: &GpuContext, cmd: vk::CommandBuffer, name: &'static str) {
        let index = self.names.len() as u32;
        assert!(index * 2 + 1 < self.capacity, "profiler: more passes than the pool holds");
        self.names.push(name);
        self.open = Some(index);
        // SAFETY: `cmd` is recording; the query index is within the pool and was reset.
        unsafe { ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, self.pool.raw(), index * 2) };
    }

    pub fn end(&mut self, ctx: &GpuContext, cmd: vk::CommandBuffer) {
        let index = self.open.take().expect("profiler: end without begin");
        // SAFETY: as in `begin`.
        unsafe { ctx.device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, self.pool.raw(), index * 2 + 1) };
    }

    /// (pass, milliseconds) in recording order; call after the frame completed.
    pub fn results(&self, ctx: &GpuContext) -> Result<Vec<(&'static str, f64)>> {
        if self.names.is_empty() {
            return Ok(Vec::new());
        }
        let mut ticks = vec![0u64; self.names.len() * 2];
        // SAFETY: the queries were written by submissions the caller waited on.
        unsafe {
            ctx.device.get_query_pool_results(
                self.pool.raw(),
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )?;
        }
        let ms_per_tick = ctx.timestamp_period as f64 / 1e6;
        // A pass recorded several times (once per screen tile) is reported once, summed.
        let mut out: Vec<(&'static str, f64)> = Vec::with_capacity(self.names.len());
        for (i, &name) in self.names.iter().enumerate() {
            let ms = ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * ms_per_tick;
            match out.iter_mut().find(|(n, _)| *n == name) {
                Some(entry) => entry.1 += ms,
                None => out.push((name, ms)),
            }
        }
        Ok(out)
    }
}
