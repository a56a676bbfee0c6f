//! Memory over many frames: host resident memory (from /proc/self/status) and the device
//! memory the renderer's allocations hold, sampled after a warm-up frame count and at the end.
//! The soak test (tests/soak.rs) and the soak bench (benches/soak.rs) both run this.

use crate::render::camera::Camera;
use crate::render::{Renderer, Submission};
use crate::settings::RenderSettings;
use anyhow::{Context as _, Result};

/// Resident host memory of this process in KiB (Linux `VmRSS`).
pub fn resident_kib() -> Result<u64> {
    let status = std::fs::read_to_string("/proc/self/status").context("reading /proc/self/status")?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).context("no VmRSS in /proc/self/status")?;
    line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).context("unreadable VmRSS")
}

/// One sample of a soak run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemorySample {
    /// Frames rendered when it was taken.
    pub frame: u64,
    pub resident_kib: u64,
    /// Bytes the device's live allocations hold.
    pub device_bytes: u64,
    pub device_objects: i64,
}

#[derive(Clone, Debug)]
pub struct SoakReport {
    pub warm: MemorySample,
    pub end: MemorySample,
    pub seconds: f64,
}

impl SoakReport {
    /// Host growth from the warm sample to the end, KiB (negative when it shrank).
    pub fn resident_growth_kib(&self) -> i64 {
        self.end.resident_kib as i64 - self.warm.resident_kib as i64
    }

    pub fn device_growth_bytes(&self) -> i64 {
        self.end.device_bytes as i64 - self.warm.device_bytes as i64
    }
}

fn sample(renderer: &Renderer, frame: u64) -> Result<MemorySample> {
    let ctx = renderer.context();
    Ok(MemorySample { frame, resident_kib: resident_kib()?, device_bytes: ctx.allocated_bytes(), device_objects: ctx.live_objects() })
}

/// Render `frames` frames (one submission each, no readback, as the viewer does) and sample
/// memory after `warm_up` frames and at the end.
pub fn run(renderer: &mut Renderer, settings: &RenderSettings, camera: &Camera, frames: u64, warm_up: u64) -> Result<SoakReport> {
    let start = std::time::Instant::now();
    let mut warm = None;
    for frame in 1..=frames {
        renderer.render(settings, camera, Submission::Single, false)?;
        if frame == warm_up {
            warm = Some(sample(renderer, frame)?);
        }
    }
    let end = sample(renderer, frames)?;
    Ok(SoakReport { warm: warm.unwrap_or(end), end, seconds: start.elapsed().as_secs_f64() })
}
