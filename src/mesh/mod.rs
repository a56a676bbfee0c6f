//! Opaque triangle meshes (a head under the hair, a floor): what the mesh pass draws.
//! Loaded from Wavefront `.obj` (`obj.rs`), placed by a scene entry.

pub mod obj;

use crate::hair::LoadError;
use glam::{DVec3, Quat, Vec3};
use std::path::Path;

/// An indexed triangle mesh with one normal per vertex and one colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Unit length, one per position.
    pub normals: Vec<Vec3>,
    /// Three per triangle, each < `positions.len()`.
    pub indices: Vec<u32>,
    /// Linear albedo.
    pub albedo: Vec3,
}

/// sRGB albedo of a mesh whose scene entry names none: a neutral skin-like grey.
pub const DEFAULT_ALBEDO_SRGB: [f32; 3] = [0.62, 0.52, 0.46];

impl Mesh {
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }

    /// Scale, rotate, translate (normals rotate with it).
    pub fn place(&mut self, translate: Vec3, rotation: Quat, scale: f32) {
        for p in &mut self.positions {
            *p = rotation * (*p * scale) + translate;
        }
        for n in &mut self.normals {
            *n = rotation * *n;
        }
    }

    /// A copy with every position moved by `offset`, added in `f64` before rounding to `f32`.
    pub fn shifted(&self, offset: DVec3) -> Mesh {
        let mut mesh = self.clone();
        for p in &mut mesh.positions {
            *p = (p.as_dvec3() + offset).as_vec3();
        }
        mesh
    }

    /// Checks that the mesh placed at `origin` (positions relative to it) can be drawn:
    /// coordinates finite and within `hair::MAX_COORDINATE`, and an extent of at least
    /// `hair::MIN_EXTENT`.
    pub fn check_placed(&self, origin: DVec3) -> Result<(), String> {
        use crate::hair::{short_number, MAX_COORDINATE, MIN_EXTENT};
        let (largest, extent) = crate::hair::magnitude_and_extent(&self.positions, origin);
        if !largest.is_finite() {
            return Err("positions are not finite (the coordinates overflow)".into());
        }
        if largest > MAX_COORDINATE {
            return Err(format!("positions reach {}, beyond the limit of ±{MAX_COORDINATE:e}", short_number(largest)));
        }
        if extent < MIN_EXTENT {
            return Err(format!("the mesh spans only {} units, less than {MIN_EXTENT:e}: too small to draw", short_number(extent)));
        }
        Ok(())
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }

    /// Checks what every reader guarantees: indices in range, a normal per position, all finite.
    pub fn validate(&self) -> Result<(), String> {
        if self.indices.is_empty() || !self.indices.len().is_multiple_of(3) {
            return Err(format!("{} indices do not make whole triangles", self.indices.len()));
        }
        if self.normals.len() != self.positions.len() {
            return Err(format!("{} normals for {} positions", self.normals.len(), self.positions.len()));
        }
        if let Some(i) = self.indices.iter().find(|&&i| i as usize >= self.positions.len()) {
            return Err(format!("index {i} past the {} positions", self.positions.len()));
        }
        if !self.positions.iter().chain(&self.normals).all(|v| v.is_finite()) {
            return Err("a position or normal is not finite".into());
        }
        Ok(())
    }
}

/// Load a mesh file (only `.obj`), with a one-line error naming it.
pub fn load(path: &Path) -> Result<Mesh, LoadError> {
    let is_obj = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if !is_obj {
        return Err(LoadError::new(path, "not a mesh this program reads (expected .obj)"));
    }
    let bytes = crate::hair::read_file(path)?;
    obj::read(path, &bytes)
}
