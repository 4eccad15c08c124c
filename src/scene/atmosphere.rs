//! The atmosphere model on the CPU (Hillaire 2020, the same one shaders/lib/atmosphere.wgsl
//! evaluates): exponential Rayleigh and Mie layers and a tent of ozone over a spherical
//! ground. It gives the sunlight and moonlight that reach the scene (the directional light's
//! colour), a coarse sky luminance for auto exposure, and the reference the GPU lookup tables
//! are tested against. Lengths are kilometres and coefficients 1/km, as in the paper.

use glam::Vec3;

use crate::settings::passes::SkyParams;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atmosphere {
    pub rayleigh: Vec3,
    pub rayleigh_height: f32,
    pub mie_scattering: f32,
    pub mie_extinction: f32,
    pub mie_height: f32,
    pub mie_g: f32,
    pub ozone: Vec3,
    pub ozone_peak: f32,
    pub ozone_half_width: f32,
    pub ground_radius: f32,
    pub top_radius: f32,
    pub ground_albedo: f32,
    pub multiple_scattering: bool,
}

crate::uniform! {
    /// Mirrors `Atmosphere` in shaders/lib/atmosphere.wgsl.
    pub struct AtmosphereGpu {
        pub rayleigh: [f32; 4],
        pub mie: [f32; 4],
        pub ozone: [f32; 4],
        pub radii: [f32; 4],
        pub misc: [f32; 4],
    }
}

impl Atmosphere {
    pub fn from_params(p: &SkyParams) -> Atmosphere {
        // The preset states coefficients per megametre (1e-6/m = 1e-3/km).
        let per_km = |v: f32| v * 1e-3;
        Atmosphere {
            rayleigh: Vec3::from(p.rayleigh_scattering) * 1e-3,
            rayleigh_height: p.rayleigh_scale_height_km,
            mie_scattering: per_km(p.mie_scattering),
            mie_extinction: per_km(p.mie_scattering + p.mie_absorption),
            mie_height: p.mie_scale_height_km,
            mie_g: p.mie_g,
            ozone: Vec3::from(p.ozone_absorption) * 1e-3,
            ozone_peak: p.ozone_peak_km,
            ozone_half_width: p.ozone_half_width_km,
            ground_radius: p.ground_radius_km,
            top_radius: p.ground_radius_km + p.atmosphere_height_km,
            ground_albedo: p.ground_albedo,
            multiple_scattering: p.multiple_scattering,
        }
    }

    pub fn gpu(&self) -> AtmosphereGpu {
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        AtmosphereGpu {
            rayleigh: v4(self.rayleigh, self.rayleigh_height),
            mie: [self.mie_scattering, self.mie_extinction, self.mie_height, self.mie_g],
            ozone: v4(self.ozone, self.ozone_peak),
            radii: [self.ground_radius, self.top_radius, self.ozone_half_width, self.ground_albedo],
            misc: [if self.multiple_scattering { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        }
    }

    /// Extinction (1/km) at altitude `h` (km).
    pub fn extinction(&self, h: f32) -> Vec3 {
        let h = h.max(0.0);
        let r = (-h / self.rayleigh_height).exp();
        let m = (-h / self.mie_height).exp();
        let o = (1.0 - (h - self.ozone_peak).abs() / self.ozone_half_width).max(0.0);
        self.rayleigh * r + Vec3::splat(self.mie_extinction * m) + self.ozone * o
    }

    /// Rayleigh (rgb) and Mie scattering coefficients (1/km) at altitude `h`.
    pub fn scattering(&self, h: f32) -> (Vec3, f32) {
        let h = h.max(0.0);
        (self.rayleigh * (-h / self.rayleigh_height).exp(), self.mie_scattering * (-h / self.mie_height).exp())
    }

    /// Distance from radius `r` along zenith cosine `mu` to the top of the atmosphere, and
    /// whether the ray meets the ground first (then the distance to the ground).
    pub fn ray_length(&self, r: f32, mu: f32) -> (f32, bool) {
        let (r, mu) = (r as f64, mu.clamp(-1.0, 1.0) as f64);
        let (rg, rt) = (self.ground_radius as f64, self.top_radius as f64);
        let disc_g = r * r * (mu * mu - 1.0) + rg * rg;
        if mu < 0.0 && disc_g >= 0.0 {
            return ((-r * mu - disc_g.sqrt()).max(0.0) as f32, true);
        }
        let disc_t = (r * r * (mu * mu - 1.0) + rt * rt).max(0.0);
        ((-r * mu + disc_t.sqrt()).max(0.0) as f32, false)
    }

    /// Transmittance from radius `r` along `mu` to the top of the atmosphere, by a midpoint
    /// sum of `steps`; zero if the ground is in the way.
    pub fn transmittance(&self, r: f32, mu: f32, steps: u32) -> Vec3 {
        let (len, ground) = self.ray_length(r, mu);
        if ground {
            return Vec3::ZERO;
        }
        let dt = len / steps.max(1) as f32;
        let mut depth = Vec3::ZERO;
        for i in 0..steps.max(1) {
            let t = (i as f32 + 0.5) * dt;
            let h = (r * r + t * t + 2.0 * r * mu * t).sqrt() - self.ground_radius;
            depth += self.extinction(h) * dt;
        }
        Vec3::new((-depth.x).exp(), (-depth.y).exp(), (-depth.z).exp())
    }

    /// Single-scattered sky luminance (cd/m^2 per lux of light at the top of the atmosphere
    /// times the light's illuminance) seen from altitude `h` (km) along `dir`, lit from
    /// `light` with illuminance `e_top`. Multiple scattering is approximated by a factor from
    /// the single-scattering albedo; this is for exposure, not for pixels.
    pub fn sky_luminance(&self, h: f32, dir: Vec3, light: Vec3, e_top: Vec3, steps: u32) -> Vec3 {
        let r = self.ground_radius + h.max(0.0);
        let (len, _) = self.ray_length(r, dir.y);
        let cos = dir.dot(light);
        let (pr, pm) = (rayleigh_phase(cos), cornette_shanks_phase(self.mie_g, cos));
        let n = steps.max(1);
        let mut lum = Vec3::ZERO;
        let mut depth = Vec3::ZERO;
        let mut prev = 0.0;
        for i in 0..n {
            let t = len * ((i as f32 + 0.5) / n as f32).powi(2);
            let dt = t - prev;
            prev = t;
            let p = Vec3::new(0.0, r, 0.0) + dir * t;
            let pr_len = p.length();
            let hh = pr_len - self.ground_radius;
            let (sr, sm) = self.scattering(hh);
            depth += self.extinction(hh) * dt;
            let t_view = Vec3::new((-depth.x).exp(), (-depth.y).exp(), (-depth.z).exp());
            let t_light = self.transmittance(pr_len, p.dot(light) / pr_len, 12);
            let ms = if self.multiple_scattering { 1.0 + 2.0 * (sr.y + sm) / self.extinction(hh).y.max(1e-9) } else { 1.0 };
            lum += t_view * t_light * (sr * pr + Vec3::splat(sm * pm)) * ms * dt;
        }
        lum * e_top
    }
}

impl Atmosphere {
    /// (r, mu) of a transmittance-LUT texel centre (Bruneton's parametrisation, texel centres at
    /// the ends), mirroring `transmittance_r_mu` in shaders/lib/atmosphere.wgsl.
    pub fn transmittance_lut_r_mu(&self, x: u32, y: u32, size: (u32, u32)) -> (f32, f32) {
        let (w, h) = (size.0 as f64, size.1 as f64);
        let uv = ((x as f64 + 0.5) / w, (y as f64 + 0.5) / h);
        let (ux, uy) = ((uv.0 * w - 0.5) / (w - 1.0), (uv.1 * h - 0.5) / (h - 1.0));
        let (rg, rt) = (self.ground_radius as f64, self.top_radius as f64);
        let big_h = (rt * rt - rg * rg).max(0.0).sqrt();
        let rho = big_h * uy.clamp(0.0, 1.0);
        let r = (rho * rho + rg * rg).sqrt();
        let (d_min, d_max) = (rt - r, rho + big_h);
        let d = d_min + ux.clamp(0.0, 1.0) * (d_max - d_min);
        let mu = if d > 0.0 { ((big_h * big_h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0) } else { 1.0 };
        (r as f32, mu as f32)
    }
}

/// Rayleigh phase function 3/(16 pi) (1 + cos^2).
pub fn rayleigh_phase(cos: f32) -> f32 {
    3.0 / (16.0 * std::f32::consts::PI) * (1.0 + cos * cos)
}

/// Henyey–Greenstein phase function (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^(3/2)).
/// 1 + g^2 - 2 g cos, written as a sum of non-negative terms so it keeps its precision at the
/// peak (cos = 1 for g > 0, cos = -1 for g < 0) even for g = +-0.999.
fn phase_denominator(g: f32, cos: f32) -> f32 {
    let d = if g >= 0.0 { (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - cos) } else { (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + cos) };
    d.max(1e-12)
}

pub fn hg_phase(g: f32, cos: f32) -> f32 {
    let d = phase_denominator(g, cos);
    (1.0 - g * g) / (4.0 * std::f32::consts::PI * d * d.sqrt())
}

/// Cornette–Shanks phase function, Hillaire's choice for the atmosphere's Mie scattering.
pub fn cornette_shanks_phase(g: f32, cos: f32) -> f32 {
    let k = 3.0 / (8.0 * std::f32::consts::PI) * (1.0 - g * g) / (2.0 + g * g);
    let d = phase_denominator(g, cos);
    k * (1.0 + cos * cos) / (d * d.sqrt())
}

/// A blend of two HG lobes (forward `g0`, backward `g1`, weight `w` on the first): what the
/// clouds use, normalised because each lobe is.
pub fn dual_lobe_hg(g0: f32, g1: f32, w: f32, cos: f32) -> f32 {
    w * hg_phase(g0, cos) + (1.0 - w) * hg_phase(g1, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates a phase function over the sphere, in angle from each pole with samples packed
    /// towards it (theta = pi/2 x^3), so the spikes of g = +-0.999 are resolved.
    fn integrate(f: impl Fn(f32) -> f32) -> (f64, f64) {
        let n = 200_000;
        let (mut total, mut mean_cos) = (0.0f64, 0.0f64);
        for pole in [1.0f64, -1.0] {
            for i in 0..n {
                let x = (i as f64 + 0.5) / n as f64;
                let theta = std::f64::consts::FRAC_PI_2 * x * x * x;
                let d_theta = std::f64::consts::FRAC_PI_2 * 3.0 * x * x / n as f64;
                let c = pole * theta.cos();
                let p = f(c as f32) as f64 * 2.0 * std::f64::consts::PI * theta.sin() * d_theta;
                total += p;
                mean_cos += p * c;
            }
        }
        (total, mean_cos)
    }

    #[test]
    fn phase_functions_integrate_to_one() {
        let (r, _) = integrate(rayleigh_phase);
        assert!((r - 1.0).abs() < 1e-4, "Rayleigh {r}");
        for g in [-0.999f32, -0.8, -0.3, 0.0, 0.3, 0.76, 0.9, 0.999] {
            let (total, mean) = integrate(|c| hg_phase(g, c));
            // g = +-0.999 is a spike 0.06 degrees wide, at the edge of f32's resolution of cos.
            let tol = if g.abs() > 0.99 { 2e-2 } else { 1e-4 };
            assert!((total - 1.0).abs() < tol, "HG g={g}: {total}");
            assert!((mean - g as f64).abs() < tol.max(1e-3), "HG mean cosine {mean} for g={g}");
            let (cs, _) = integrate(|c| cornette_shanks_phase(g, c));
            assert!((cs - 1.0).abs() < tol, "Cornette-Shanks g={g}: {cs}");
            let (dl, _) = integrate(|c| dual_lobe_hg(g, -0.3, 0.7, c));
            assert!((dl - 1.0).abs() < tol, "dual lobe g={g}: {dl}");
        }
        assert!((hg_phase(0.0, 0.3) - 1.0 / (4.0 * std::f32::consts::PI)).abs() < 1e-7);
    }

    #[test]
    fn transmittance_reddens_towards_the_horizon() {
        let a = Atmosphere::from_params(&SkyParams::default());
        let r = a.ground_radius + 0.01;
        let zenith = a.transmittance(r, 1.0, 500);
        let horizon = a.transmittance(r, 0.0, 500);
        // Zenith optical depth: Rayleigh 8 km, Mie 1.2 km, ozone 15 km equivalent.
        let tau_blue = 33.1e-3 * 8.0 * (-0.01f32 / 8.0).exp() + 4.44e-3 * 1.2 * (-0.01f32 / 1.2).exp() + 0.085e-3 * 15.0;
        assert!((zenith.z - (-tau_blue).exp()).abs() < 2e-3, "{zenith} vs {}", (-tau_blue).exp());
        assert!(horizon.x / horizon.z > 50.0, "horizon sun is red: {horizon}");
        assert_eq!(a.transmittance(r, -0.5, 100), Vec3::ZERO);
    }
}
