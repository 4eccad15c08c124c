//! The camera: view and reverse-Z projection matrices from the preset.

use glam::{Mat4, Vec3};

use super::preset::CameraParams;

#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub position: Vec3,
    pub view_from_world: Mat4,
    pub clip_from_view: Mat4,
    pub fov_y_rad: f32,
    pub aspect: f32,
    pub near_m: f32,
    pub far_m: f32,
}

impl Camera {
    pub fn from_params(p: &CameraParams, width: u32, height: u32) -> Camera {
        let position = Vec3::from(p.position);
        let target = Vec3::from(p.target);
        let forward = (target - position).try_normalize().unwrap_or(-Vec3::Z);
        // Looking straight up or down: any up vector perpendicular to the view works.
        let up = if forward.cross(Vec3::Y).length_squared() < 1e-8 { Vec3::Z } else { Vec3::Y };
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        let fov_y_rad = p.fov_deg.clamp(0.5, 179.0).to_radians();
        let near_m = p.near_m.max(1e-4);
        let far_m = p.far_m.max(near_m * 2.0);
        Camera {
            position,
            view_from_world: glam::camera::rh::view::look_to_mat4(position, forward, up),
            // Reverse-Z: swapping near and far maps near to depth 1 and far to 0.
            clip_from_view: glam::camera::rh::proj::directx::perspective(fov_y_rad, aspect, far_m, near_m),
            fov_y_rad,
            aspect,
            near_m,
            far_m,
        }
    }

    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view * self.view_from_world
    }

    /// World-space corners of the view frustum between view distances `near` and `far`.
    pub fn frustum_corners(&self, near: f32, far: f32) -> [Vec3; 8] {
        let world_from_view = self.view_from_world.inverse();
        let ty = (self.fov_y_rad * 0.5).tan();
        let tx = ty * self.aspect;
        let mut out = [Vec3::ZERO; 8];
        for (i, d) in [near, far].into_iter().enumerate() {
            for (j, (sx, sy)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].into_iter().enumerate() {
                out[i * 4 + j] = world_from_view.transform_point3(Vec3::new(sx * tx * d, sy * ty * d, -d));
            }
        }
        out
    }
}
