//! Frame assembly: passes declare the resources they read and write, the recorder places
//! the barriers (and image layout transitions) between them, and wraps each pass in a
//! timestamp pair. Passes never write barriers themselves.
//!
//! Two submission modes: one command buffer per frame (normal), or one submission per pass
//! (`Submission::PerPass`, used by `--stats`), because lavapipe misplaces timestamps inside
//! one command buffer; with per-pass submission the per-pass times are right everywhere.

use crate::gpu::memory::ResourceId;
use crate::gpu::{Buffer, GpuContext, Image, Profiler, Submitter};
use anyhow::Result;
use ash::vk;
use std::collections::HashMap;
use std::sync::Weak;

/// Where in the pipeline a shader access happens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
    Compute,
}

impl Stage {
    fn flags(self) -> vk::PipelineStageFlags2 {
        match self {
            Stage::Vertex => vk::PipelineStageFlags2::VERTEX_SHADER,
            Stage::Fragment => vk::PipelineStageFlags2::FRAGMENT_SHADER,
            Stage::Compute => vk::PipelineStageFlags2::COMPUTE_SHADER,
        }
    }
}

/// How a pass uses a resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Use {
    ColorAttachment,
    DepthAttachment,
    /// Depth test without depth writes.
    DepthTest,
    /// A sampled image, or a buffer read as a uniform texel buffer.
    Sampled(Stage),
    StorageRead(Stage),
    /// Storage write (or read-modify-write, atomics).
    StorageWrite(Stage),
    IndexInput,
    TransferSrc,
    TransferDst,
    HostRead,
}

impl Use {
    fn writes(self) -> bool {
        matches!(self, Use::ColorAttachment | Use::DepthAttachment | Use::StorageWrite(_) | Use::TransferDst)
    }

    fn info(self) -> (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout) {
        use vk::AccessFlags2 as A;
        use vk::ImageLayout as L;
        use vk::PipelineStageFlags2 as S;
        let tests = S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS;
        match self {
            Use::ColorAttachment => (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
            Use::DepthAttachment => (
                tests,
                A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                L::DEPTH_ATTACHMENT_OPTIMAL,
            ),
            Use::DepthTest => (tests, A::DEPTH_STENCIL_ATTACHMENT_READ, L::DEPTH_READ_ONLY_OPTIMAL),
            Use::Sampled(s) => (s.flags(), A::SHADER_SAMPLED_READ, L::SHADER_READ_ONLY_OPTIMAL),
            Use::StorageRead(s) => (s.flags(), A::SHADER_STORAGE_READ, L::GENERAL),
            Use::StorageWrite(s) => (s.flags(), A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE, L::GENERAL),
            Use::IndexInput => (S::INDEX_INPUT, A::INDEX_READ, L::UNDEFINED),
            Use::TransferSrc => (S::ALL_TRANSFER, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
            Use::TransferDst => (S::ALL_TRANSFER, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
            Use::HostRead => (S::HOST, A::HOST_READ, L::UNDEFINED),
        }
    }
}

/// A resource a pass touches.
#[derive(Clone, Copy)]
pub enum Resource<'a> {
    Image(&'a Image),
    Buffer(&'a Buffer),
}

pub fn image(image: &Image, how: Use) -> (Resource<'_>, Use) {
    (Resource::Image(image), how)
}

pub fn buffer(buffer: &Buffer, how: Use) -> (Resource<'_>, Use) {
    (Resource::Buffer(buffer), how)
}

/// What the GPU last did to a resource, enough to order the next access after it.
#[derive(Clone, Copy, Debug)]
struct State {
    layout: vk::ImageLayout,
    write_stages: vk::PipelineStageFlags2,
    write_access: vk::AccessFlags2,
    /// Stages already ordered after the last write.
    read_stages: vk::PipelineStageFlags2,
}

impl Default for State {
    fn default() -> Self {
        State {
            layout: vk::ImageLayout::UNDEFINED,
            write_stages: vk::PipelineStageFlags2::NONE,
            write_access: vk::AccessFlags2::NONE,
            read_stages: vk::PipelineStageFlags2::NONE,
        }
    }
}

/// Synchronisation state of every resource, kept across frames. Keyed by the resources'
/// unique ids (never reused, unlike handles); an entry goes when its resource is dropped
/// (`prune`, at the start of every frame), so no owner has to tell the tracker.
#[derive(Clone, Default)]
pub struct ResourceStates {
    states: HashMap<u64, (Weak<()>, State)>,
}

type Transition = (vk::PipelineStageFlags2, vk::AccessFlags2, vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout, vk::ImageLayout);

impl ResourceStates {
    /// Forget every resource whose owner dropped it.
    pub fn prune(&mut self) {
        self.states.retain(|_, (alive, _)| alive.strong_count() > 0);
    }

    /// Resources tracked now.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The barrier that orders `how` after whatever came before, if one is needed; updates state.
    fn transition(&mut self, id: &ResourceId, is_image: bool, how: Use) -> Option<Transition> {
        let state = &mut self.states.entry(id.id).or_insert_with(|| (id.token(), State::default())).1;
        let (stages, access, layout) = how.info();
        let layout = if is_image { layout } else { vk::ImageLayout::UNDEFINED };
        let layout_change = is_image && layout != state.layout;
        if how.writes() || layout_change {
            let barrier = (state.write_stages | state.read_stages, state.write_access, stages, access, state.layout, layout);
            state.layout = layout;
            if how.writes() {
                state.write_stages = stages;
                state.write_access = access;
                state.read_stages = vk::PipelineStageFlags2::NONE;
            } else {
                // The layout transition is the last write; this read is ordered after it.
                state.write_stages = stages;
                state.write_access = vk::AccessFlags2::NONE;
                state.read_stages = stages;
            }
            return Some(barrier);
        }
        if state.write_stages == vk::PipelineStageFlags2::NONE || state.read_stages.contains(stages) {
            state.read_stages |= stages;
            return None;
        }
        state.read_stages |= stages;
        Some((state.write_stages, state.write_access, stages, access, state.layout, state.layout))
    }
}

/// Record into `cmd` the barriers that order `uses` after what `states` knows of, and update
/// `states`. For command buffers recorded outside a `FrameRecorder` (the viewer's present).
pub fn record_barriers(ctx: &GpuContext, states: &mut ResourceStates, cmd: vk::CommandBuffer, uses: &[(Resource<'_>, Use)]) {
    let mut image_barriers = Vec::new();
    let mut memory_barriers = Vec::new();
    for (resource, how) in uses {
        match resource {
            Resource::Image(img) => {
                if let Some((ss, sa, ds, da, old, new)) = states.transition(&img.id, true, *how) {
                    image_barriers.push(
                        vk::ImageMemoryBarrier2::default()
                            .src_stage_mask(ss)
                            .src_access_mask(sa)
                            .dst_stage_mask(ds)
                            .dst_access_mask(da)
                            .old_layout(old)
                            .new_layout(new)
                            .image(img.raw)
                            .subresource_range(crate::gpu::memory::full_range(img.aspect)),
                    );
                }
            }
            Resource::Buffer(buf) => {
                if let Some((ss, sa, ds, da, _, _)) = states.transition(&buf.id, false, *how) {
                    memory_barriers.push(
                        vk::MemoryBarrier2::default()
                            .src_stage_mask(ss)
                            .src_access_mask(sa)
                            .dst_stage_mask(ds)
                            .dst_access_mask(da),
                    );
                }
            }
        }
    }
    if !image_barriers.is_empty() || !memory_barriers.is_empty() {
        let dependency =
            vk::DependencyInfo::default().image_memory_barriers(&image_barriers).memory_barriers(&memory_barriers);
        // SAFETY: `cmd` is recording (the caller's contract); the barriers name live resources.
        unsafe { ctx.device.cmd_pipeline_barrier2(cmd, &dependency) };
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Submission {
    /// The whole frame in one command buffer (normal frames).
    Single,
    /// One submission per pass, waited on, so timestamps are right on every driver.
    PerPass,
}

/// Records one frame's passes. Transactional: the tracked resource states advance as barriers
/// are recorded, and if the frame is abandoned (an error, before its commands were submitted)
/// they go back to what the last submission left, so the next frame's barriers start from
/// the layouts the resources really have.
pub struct FrameRecorder<'a> {
    ctx: &'a GpuContext,
    profiler: &'a mut Profiler,
    states: &'a mut ResourceStates,
    /// The states as of the last successful submission.
    committed: ResourceStates,
    finished: bool,
    submission: Submission,
    submitter: &'a mut Submitter,
    /// Passes opened with `begin_pass` and not yet ended: inside one, `pass` is a step.
    open: u32,
}

impl<'a> FrameRecorder<'a> {
    pub fn new(
        ctx: &'a GpuContext,
        submitter: &'a mut Submitter,
        profiler: &'a mut Profiler,
        states: &'a mut ResourceStates,
        submission: Submission,
    ) -> FrameRecorder<'a> {
        profiler.begin_frame(ctx);
        states.prune();
        let committed = states.clone();
        FrameRecorder { ctx, profiler, states, committed, finished: false, submission, submitter, open: 0 }
    }

    fn command_buffer(&mut self) -> Result<vk::CommandBuffer> {
        self.submitter.begin(self.ctx)
    }

    fn submit(&mut self) -> Result<()> {
        if self.submitter.is_recording() {
            self.submitter.end_and_wait(self.ctx)?;
            self.committed = self.states.clone();
        }
        Ok(())
    }

    /// Add a pass: barriers for `uses`, a timestamp pair named `name`, then `record`. Inside
    /// an open pass (`begin_pass`) it is one more step of that pass: this is how one technique
    /// records several hair styles under one timing.
    pub fn pass(
        &mut self,
        name: &'static str,
        uses: &[(Resource<'_>, Use)],
        record: impl FnOnce(&GpuContext, vk::CommandBuffer),
    ) -> Result<()> {
        if self.open > 0 {
            return self.step(uses, record);
        }
        self.begin_pass(name)?;
        self.step(uses, record)?;
        self.end_pass()
    }

    /// Open a pass of several steps under one timestamp pair (e.g. clear, scatter, build).
    /// Passes opened inside it are part of it: the outermost name and timing count.
    pub fn begin_pass(&mut self, name: &'static str) -> Result<()> {
        let cmd = self.command_buffer()?;
        if self.open == 0 {
            self.profiler.begin(self.ctx, cmd, name);
        }
        self.open += 1;
        Ok(())
    }

    /// One step of the open pass: barriers for `uses`, then `record`.
    pub fn step(&mut self, uses: &[(Resource<'_>, Use)], record: impl FnOnce(&GpuContext, vk::CommandBuffer)) -> Result<()> {
        let cmd = self.command_buffer()?;
        self.emit_barriers(cmd, uses);
        record(self.ctx, cmd);
        Ok(())
    }

    pub fn end_pass(&mut self) -> Result<()> {
        anyhow::ensure!(self.open > 0, "end_pass without begin_pass");
        self.open -= 1;
        if self.open > 0 {
            return Ok(());
        }
        let cmd = self.command_buffer()?;
        self.profiler.end(self.ctx, cmd);
        if self.submission == Submission::PerPass {
            self.submit()?;
        }
        Ok(())
    }

    /// Order later accesses (`uses`) after earlier ones without a pass of their own, e.g. a
    /// host read of a readback buffer after the frame.
    pub fn barrier(&mut self, uses: &[(Resource<'_>, Use)]) -> Result<()> {
        let cmd = self.command_buffer()?;
        self.emit_barriers(cmd, uses);
        if self.submission == Submission::PerPass {
            self.submit()?;
        }
        Ok(())
    }

    fn emit_barriers(&mut self, cmd: vk::CommandBuffer, uses: &[(Resource<'_>, Use)]) {
        record_barriers(self.ctx, self.states, cmd, uses);
    }

    /// Submit what is left and wait; returns (pass, ms) and the frame's GPU time.
    pub fn finish(mut self) -> Result<(Vec<(&'static str, f64)>, f64)> {
        self.submit()?;
        self.finished = true;
        let passes = self.profiler.results(self.ctx)?;
        let total = passes.iter().map(|(_, ms)| ms).sum();
        Ok((passes, total))
    }
}

impl Drop for FrameRecorder<'_> {
    fn drop(&mut self) {
        if !self.finished {
            // Commands recorded since the last submission never ran.
            self.submitter.abandon();
            *self.states = std::mem::take(&mut self.committed);
        }
    }
}
