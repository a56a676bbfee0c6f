//! The viewer's camera: orbit (yaw, pitch) around a look-at point, zoom in bounding radii,
//! pan of the look-at point. Pure state, no window: tested on its own.

use crate::render::camera::Camera;
use crate::settings::RenderSettings;
use glam::Vec3;

/// Degrees of yaw or pitch per pixel of left-drag.
pub const DEGREES_PER_PIXEL: f32 = 0.25;
/// Zoom range, in bounding radii.
pub const MIN_RADII: f32 = 0.5;
pub const MAX_RADII: f32 = 50.0;
/// Fraction of the distance one wheel line zooms.
pub const ZOOM_PER_LINE: f32 = 0.1;
const MAX_PITCH: f32 = 89.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// The framed sphere.
    pub center: Vec3,
    pub radius: f32,
    /// Degrees, as the `camera_yaw` / `camera_pitch` settings.
    pub yaw: f32,
    pub pitch: f32,
    /// Distance from the look-at point, in radii.
    pub radii: f32,
    /// Look-at point minus `center` (panning).
    pub pan: Vec3,
}

impl Orbit {
    /// Start where the headless program would look from.
    pub fn new(center: Vec3, radius: f32, distance_radii: Option<f32>, settings: &RenderSettings, aspect: f32) -> Orbit {
        let radii = distance_radii
            .unwrap_or_else(|| Camera::default_distance_radii(settings.fov.to_radians(), aspect))
            .clamp(MIN_RADII, MAX_RADII);
        Orbit { center, radius, yaw: settings.camera_yaw, pitch: settings.camera_pitch, radii, pan: Vec3::ZERO }
    }

    /// Left-drag by (dx, dy) pixels: dragging right turns the hair right, dragging down tilts it down.
    pub fn rotate(&mut self, dx: f32, dy: f32) {
        self.yaw = (self.yaw - dx * DEGREES_PER_PIXEL).rem_euclid(360.0);
        self.pitch = (self.pitch + dy * DEGREES_PER_PIXEL).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Wheel by `lines` (positive: away from the user, zooms in).
    pub fn zoom(&mut self, lines: f32) {
        self.radii = (self.radii * (1.0 - ZOOM_PER_LINE).powf(lines)).clamp(MIN_RADII, MAX_RADII);
    }

    /// Middle-drag by (dx, dy) pixels in a view `height` pixels tall: the look-at point moves
    /// so that the hair follows the cursor.
    pub fn pan_by(&mut self, dx: f32, dy: f32, fov_y_degrees: f32, height: u32) {
        let camera = self.camera_raw(fov_y_degrees, 1.0);
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let distance = self.radii * self.radius;
        let per_pixel = 2.0 * distance * (fov_y_degrees.to_radians() * 0.5).tan() / height.max(1) as f32;
        self.pan += (-right * dx + up * dy) * per_pixel;
        // Keep the hair reachable: the look-at point stays within a few radii of it.
        let limit = 4.0 * self.radius;
        if self.pan.length() > limit {
            self.pan = self.pan.normalize() * limit;
        }
    }

    fn frame_settings(fov_y_degrees: f32, yaw: f32, pitch: f32) -> RenderSettings {
        let mut s = RenderSettings::default();
        // Brought into the settings' bounds first (the orbit keeps them there anyway).
        let (yaw, pitch) = (yaw.rem_euclid(360.0), pitch.clamp(-MAX_PITCH, MAX_PITCH));
        s.edit(|d| (d.fov, d.camera_yaw, d.camera_pitch) = (fov_y_degrees.clamp(1.0, 179.0), yaw, pitch))
            .expect("a field of view, yaw and pitch within the settings' bounds");
        s
    }

    fn camera_raw(&self, fov_y_degrees: f32, aspect: f32) -> Camera {
        let s = Self::frame_settings(fov_y_degrees, self.yaw, self.pitch);
        Camera::framing(self.center + self.pan, self.radius, Some(self.radii), &s, aspect)
    }

    /// The eye's position (content coordinates).
    pub fn eye(&self, fov_y_degrees: f32) -> Vec3 {
        self.camera_raw(fov_y_degrees, 1.0).eye
    }

    /// Put the eye at `eye` (content coordinates), keeping the look-at point: yaw, pitch and
    /// distance follow (the distance within the zoom range).
    pub fn set_eye(&mut self, eye: Vec3) {
        let offset = eye - (self.center + self.pan);
        let length = offset.length();
        if !(length.is_finite() && length > 0.0) {
            return;
        }
        let d = offset / length;
        self.pitch = d.y.clamp(-1.0, 1.0).asin().to_degrees().clamp(-MAX_PITCH, MAX_PITCH);
        self.yaw = d.x.atan2(d.z).to_degrees().rem_euclid(360.0);
        self.radii = (length / self.radius).clamp(MIN_RADII, MAX_RADII);
    }

    /// The camera for a frame with these settings (field of view) and aspect.
    pub fn camera(&self, settings: &RenderSettings, aspect: f32) -> Camera {
        // Near and far around the hair, wherever the look-at point was panned to.
        let s = Self::frame_settings(settings.fov, self.yaw, self.pitch);
        Camera::framing_towards(self.center, self.radius, self.center + self.pan, Some(self.radii), &s, aspect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit() -> Orbit {
        Orbit::new(Vec3::new(1.0, 2.0, 3.0), 2.0, Some(4.0), &RenderSettings::default(), 16.0 / 9.0)
    }

    #[test]
    fn setting_the_eye_moves_yaw_pitch_and_distance_about_the_look_at_point() {
        let mut o = orbit();
        o.pan = Vec3::new(0.5, -0.25, 0.0);
        let target = o.center + o.pan;
        // 10 units from the look-at point (5 radii), up and to the side.
        let eye = target + Vec3::new(6.0, 0.0, 8.0).normalize() * 10.0 * 30f32.to_radians().cos() + Vec3::Y * 10.0 * 30f32.to_radians().sin();
        o.set_eye(eye);
        assert!((o.eye(45.0) - eye).length() < 1e-4, "{} against {eye}", o.eye(45.0));
        assert!((o.pitch - 30.0).abs() < 1e-3 && (o.radii - 5.0).abs() < 1e-4, "{o:?}");
        assert!((o.yaw - 6f32.atan2(8.0).to_degrees()).abs() < 1e-3, "{o:?}");
        // The look-at point stays; the camera still looks at it.
        assert!((o.camera(&RenderSettings::default(), 1.0).target - target).length() < 1e-5);
        // The eye on the look-at point says nothing about a direction: ignored.
        let before = o;
        o.set_eye(target);
        assert_eq!(o, before);
    }

    #[test]
    fn starts_where_the_headless_camera_does() {
        let s = RenderSettings::default();
        let o = orbit();
        let a = o.camera(&s, 16.0 / 9.0);
        let b = Camera::framing(o.center, o.radius, Some(4.0), &s, 16.0 / 9.0);
        assert!((a.eye - b.eye).length() < 1e-4 && (a.target - b.target).length() < 1e-4);
        assert!((a.near - b.near).abs() < 1e-4 && (a.far - b.far).abs() < 1e-4);
    }

    #[test]
    fn zoom_is_clamped() {
        let mut o = orbit();
        o.zoom(1000.0);
        assert_eq!(o.radii, MIN_RADII);
        o.zoom(-1000.0);
        assert_eq!(o.radii, MAX_RADII);
        o.radii = 4.0;
        o.zoom(1.0);
        assert!(o.radii < 4.0);
    }

    #[test]
    fn rotation_keeps_the_distance_and_clamps_pitch() {
        let s = RenderSettings::default();
        let mut o = orbit();
        let before = o.camera(&s, 1.0);
        o.rotate(100.0, 0.0);
        let after = o.camera(&s, 1.0);
        assert!((after.eye - before.eye).length() > 0.1);
        assert!(((after.eye - after.target).length() - 8.0).abs() < 1e-3);
        o.rotate(0.0, 1e6);
        assert_eq!(o.pitch, MAX_PITCH);
    }

    #[test]
    fn pan_moves_the_look_at_point_sideways() {
        let s = RenderSettings::default();
        let mut o = orbit();
        let before = o.camera(&s, 1.0);
        o.pan_by(10.0, 0.0, s.fov, 100);
        let after = o.camera(&s, 1.0);
        let moved = after.target - before.target;
        assert!(moved.length() > 0.0);
        let forward = (before.target - before.eye).normalize();
        assert!(moved.dot(forward).abs() < 1e-4, "pan moved along the view direction");
        assert!(after.near > 0.0 && after.far > after.near);
    }
}
