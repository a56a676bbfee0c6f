//! Camera rays: the inverse of `render::camera::Camera`'s projection, pixel coordinates as the
//! GPU's (x right, y down, pixel (i, j) covering [i, i + 1) × [j, j + 1)), clipped to the same
//! near and far planes.

use crate::render::camera::Camera;
use glam::Vec3;

pub(crate) struct CameraRays {
    eye: Vec3,
    forward: Vec3,
    /// World step per pixel to the right and downwards on the plane at depth 1.
    right: Vec3,
    down: Vec3,
    /// The direction through the top-left corner of the image, at depth 1.
    corner: Vec3,
    near: f32,
    far: f32,
}

impl CameraRays {
    pub fn new(camera: &Camera, width: u32, height: u32) -> CameraRays {
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(camera.up).normalize();
        let up = right.cross(forward);
        let half_y = (camera.fov_y * 0.5).tan();
        let half_x = half_y * camera.aspect;
        CameraRays {
            eye: camera.eye,
            forward,
            right: right * (2.0 * half_x / width as f32),
            down: -up * (2.0 * half_y / height as f32),
            corner: forward - right * half_x + up * half_y,
            near: camera.near,
            far: camera.far,
        }
    }

    /// The ray through image point (`x`, `y`) in pixels: origin, unit direction, and the ray
    /// parameters of the near and far planes.
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> (Vec3, Vec3, f32, f32) {
        let through = self.corner + self.right * x + self.down * y;
        let dir = through.normalize();
        let depth_per_t = dir.dot(self.forward);
        (self.eye, dir, self.near / depth_per_t, self.far / depth_per_t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::RenderSettings;

    #[test]
    fn rays_go_through_the_points_the_camera_projects_there() {
        let settings = RenderSettings::default();
        let camera = Camera::framing(Vec3::new(1.0, 2.0, 3.0), 4.0, None, &settings, 16.0 / 9.0);
        let (w, h) = (320, 180);
        let rays = CameraRays::new(&camera, w, h);
        for (x, y) in [(0.5, 0.5), (160.0, 90.0), (300.25, 20.75), (10.0, 170.0)] {
            let (o, d, near, far) = rays.ray(x, y);
            let point = o + d * ((near + far) * 0.5);
            let p = camera.project(point, w, h).unwrap();
            assert!((p.x - x).abs() < 1e-3 && (p.y - y).abs() < 1e-3, "({x}, {y}) → {p}");
            // The near and far parameters land on depth 0 and 1.
            assert!(camera.project(o + d * near, w, h).unwrap().z.abs() < 1e-3);
            assert!((camera.project(o + d * far, w, h).unwrap().z - 1.0).abs() < 1e-3);
        }
    }
}
