//! Opaque triangle meshes (a head under the hair, a floor): what the mesh pass draws.
//! Loaded from Wavefront `.obj` (`obj.rs`), placed by a scene entry.

pub mod obj;

use crate::hair::LoadError;
use glam::{Quat, Vec3};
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

    /// Scale, rotate about +Y by `rotate_y` degrees, translate (normals rotate with it).
    pub fn place(&mut self, translate: Vec3, rotate_y: f32, scale: f32) {
        let rotation = Quat::from_rotation_y(rotate_y.to_radians());
        for p in &mut self.positions {
            *p = rotation * (*p * scale) + translate;
        }
        for n in &mut self.normals {
            *n = rotation * *n;
        }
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
