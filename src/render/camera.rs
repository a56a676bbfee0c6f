//! A look-at camera that frames the hair's bounding sphere.

use crate::settings::RenderSettings;
use glam::{Mat4, Vec3, Vec4};

/// Fraction of the view's smaller extent that the bounding sphere fills by default.
pub const DEFAULT_FILL: f32 = 0.6;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    pub aspect: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// Distance, in bounding-sphere radii, at which the sphere spans `DEFAULT_FILL` of the
    /// view's height (or width, when the view is taller than wide).
    pub fn default_distance_radii(fov_y: f32, aspect: f32) -> f32 {
        let half_y = (fov_y * 0.5).tan();
        let half = half_y.min(half_y * aspect);
        1.0 / (DEFAULT_FILL * half)
    }

    /// Orbit the sphere (center, radius) at `distance_radii` (or the default framing),
    /// using the settings' yaw, pitch and field of view.
    pub fn framing(center: Vec3, radius: f32, distance_radii: Option<f32>, settings: &RenderSettings, aspect: f32) -> Camera {
        let fov_y = settings.fov.to_radians();
        let radii = distance_radii.unwrap_or_else(|| Self::default_distance_radii(fov_y, aspect));
        let distance = radius * radii;
        let (yaw, pitch) = (settings.camera_yaw.to_radians(), settings.camera_pitch.to_radians());
        let direction = Vec3::new(yaw.sin() * pitch.cos(), pitch.sin(), yaw.cos() * pitch.cos());
        let eye = center + direction * distance;
        // Tight near/far around the sphere keeps depth precision where the hair is.
        let near = (distance - radius * 1.05).max(radius * 1e-3);
        let far = distance + radius * 1.05;
        Camera { eye, target: center, up: Vec3::Y, fov_y, aspect, near, far }
    }

    /// `framing` around a look-at point `target` other than the sphere's centre: near and far
    /// still enclose the sphere.
    pub fn framing_towards(center: Vec3, radius: f32, target: Vec3, distance_radii: Option<f32>, settings: &RenderSettings, aspect: f32) -> Camera {
        let mut camera = Self::framing(target, radius, distance_radii, settings, aspect);
        let d = (center - camera.eye).length();
        camera.near = (d - radius * 1.05).max(radius * 1e-3);
        camera.far = d + radius * 1.05;
        camera
    }

    /// Right-handed look-at: the camera looks down its -Z axis.
    pub fn view(&self) -> Mat4 {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        Mat4::from_cols(
            Vec4::new(right.x, up.x, -forward.x, 0.0),
            Vec4::new(right.y, up.y, -forward.y, 0.0),
            Vec4::new(right.z, up.z, -forward.z, 0.0),
            Vec4::new(-right.dot(self.eye), -up.dot(self.eye), forward.dot(self.eye), 1.0),
        )
    }

    /// Perspective into Vulkan clip space: depth 0 (near) to 1 (far), y pointing down.
    pub fn projection(&self) -> Mat4 {
        let g = 1.0 / (self.fov_y * 0.5).tan();
        let (n, f) = (self.near, self.far);
        Mat4::from_cols(
            Vec4::new(g / self.aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -g, 0.0, 0.0),
            Vec4::new(0.0, 0.0, f / (n - f), -1.0),
            Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
        )
    }

    pub fn view_projection(&self) -> Mat4 {
        self.projection() * self.view()
    }

    /// Where a world point lands in pixels (x right, y down) and its depth (0..1).
    pub fn project(&self, point: Vec3, width: u32, height: u32) -> Option<Vec3> {
        let clip = self.view_projection() * point.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(Vec3::new((ndc.x + 1.0) * 0.5 * width as f32, (ndc.y + 1.0) * 0.5 * height as f32, ndc.z))
    }
}

/// The light's box is this much wider than the sphere it covers (no strand on its edge).
pub const LIGHT_BOX_MARGIN: f32 = 1.02;

/// World → light clip space for a directional light: an orthographic box around the
/// bounding sphere, looking along -`to_light`, depth 0 (nearest the light) to 1.
pub fn light_view_projection(center: Vec3, radius: f32, to_light: Vec3) -> Mat4 {
    let r = radius * LIGHT_BOX_MARGIN;
    let up = if to_light.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let eye = center + to_light * (2.0 * r);
    let view = Camera { eye, target: center, up, fov_y: 1.0, aspect: 1.0, near: 1.0, far: 2.0 }.view();
    // View-space z runs from -r (sphere front) to -3r (back); map it to depth 0..1.
    let (near, far) = (r, 3.0 * r);
    let ortho = Mat4::from_cols(
        Vec4::new(1.0 / r, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0 / r, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -1.0 / (far - near), 0.0),
        Vec4::new(0.0, 0.0, -near / (far - near), 1.0),
    );
    ortho * view
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_framing_fills_sixty_percent_of_the_height() {
        let settings = RenderSettings::default();
        let cam = Camera::framing(Vec3::new(1.0, 2.0, 3.0), 5.0, None, &settings, 16.0 / 9.0);
        // A point on the sphere's silhouette, straight above the centre as seen from the eye.
        let forward = (cam.target - cam.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let d = (cam.target - cam.eye).length();
        let r = 5.0;
        // The tangent point of a sphere seen from distance d subtends asin(r/d).
        let angle = (r / d).asin();
        let top = cam.eye + (forward * angle.cos() + up * angle.sin()) * d;
        let p = cam.project(top, 1280, 720).unwrap();
        let fill = (360.0 - p.y) / 360.0;
        assert!((fill - 0.6).abs() < 0.03, "sphere fills {fill} of the half height");
    }
}
