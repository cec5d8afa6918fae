//! Smoothing kernels in two dimensions.
//!
//! Both kernels have compact support of radius `2h`. With `q = r/h`:
//!
//! * Cubic spline M4 (Monaghan & Lattanzio 1985), 2D normalisation `σ = 10/(7π h²)`:
//!   `W = σ (1 − 3/2 q² + 3/4 q³)` for `0 ≤ q < 1`, `W = σ/4 (2 − q)³` for `1 ≤ q < 2`.
//! * Wendland C2 (Wendland 1995; Dehnen & Aly 2012), 2D normalisation `σ = 7/(4π h²)`:
//!   `W = σ (1 − q/2)⁴ (2q + 1)` for `0 ≤ q < 2`.
//!
//! Both integrate to one over the plane (checked by a unit test below).

use super::lanes::{pick, Lanes};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Smoothing kernel choice. Default: cubic spline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// Cubic spline M4, the paper's kernel.
    #[default]
    CubicSpline,
    /// Wendland C2: no pairing instability, smoother at large neighbour counts.
    WendlandC2,
}

const _: () = assert!(
    Kernel::SUPPORT == 2.0,
    "the distance tests use h_i + h_j as the support radius"
);

impl Kernel {
    /// Support radius in units of h. The pair loop's distance tests (`scheme.rs`,
    /// `lanes.rs`) take the pair's support radius `SUPPORT·(h_i + h_j)/2` as `h_i + h_j`,
    /// which the assertion below holds them to.
    pub const SUPPORT: f64 = 2.0;

    /// The kernel-smoothed distance from the axis of a point at radius `r ≥ 0`,
    /// `r̃ = ∫ |r′| W̄(r − r′) dr′`, W̄ the kernel's 1D marginal (W integrated along z): what a
    /// sum over the particles and their mirror images across r = 0 gives for |r| (García-Senz,
    /// Relaño, Cabezón & Bravo 2009, MNRAS 392, 346, their f1 = r/r̃). `r̃ = r` from `r ≥ 2h`,
    /// `r̃ > r` inside. Tabulated once per kernel on 801 points of r/h, interpolated linearly.
    pub fn smoothed_radius(self, r: f64, h: f64) -> f64 {
        let z = r / h;
        if z >= Self::SUPPORT {
            return r;
        }
        let t = self.smoothed_radius_table();
        let u = z / Self::SUPPORT * (t.len() - 1) as f64;
        let k = (u as usize).min(t.len() - 2);
        let f = u - k as f64;
        h * (t[k] * (1.0 - f) + t[k + 1] * f)
    }

    /// `r̃/h` at `r/h = 2k/(n − 1)`: `r̃ = ζ + 2 ∫_ζ^2 (u − ζ) W̄(u) du` with
    /// `W̄(u) = 2 ∫_0^√(4−u²) W(√(u² + v²)) dv` (h = 1), by Simpson's rule.
    fn smoothed_radius_table(self) -> &'static [f64] {
        use std::sync::OnceLock;
        static TABLES: [OnceLock<Vec<f64>>; 2] = [OnceLock::new(), OnceLock::new()];
        let idx = match self {
            Kernel::CubicSpline => 0,
            Kernel::WendlandC2 => 1,
        };
        TABLES[idx].get_or_init(|| {
            let simpson = |a: f64, b: f64, n: usize, f: &dyn Fn(f64) -> f64| {
                let hh = (b - a) / n as f64;
                let mut s = f(a) + f(b);
                for i in 1..n {
                    s += f(a + i as f64 * hh) * if i % 2 == 1 { 4.0 } else { 2.0 };
                }
                s * hh / 3.0
            };
            let marginal = |u: f64| {
                let top = (4.0 - u * u).max(0.0).sqrt();
                2.0 * simpson(0.0, top, 200, &|v| self.w((u * u + v * v).sqrt(), 1.0))
            };
            // W̄ on a fine grid of [0, 2], then the moments from it.
            let m = 2000;
            let wbar: Vec<f64> = (0..=m)
                .map(|k| marginal(2.0 * k as f64 / m as f64))
                .collect();
            let n = 801;
            (0..n)
                .map(|k| {
                    let z = 2.0 * k as f64 / (n - 1) as f64;
                    let du = 2.0 / m as f64;
                    // Trapezoidal over the grid points u ≥ ζ (the integrand vanishes at u = ζ).
                    let mut s = 0.0;
                    for (j, w) in wbar.iter().enumerate() {
                        let u = j as f64 * du;
                        if u > z {
                            let wt = if j == m { 0.5 } else { 1.0 };
                            s += wt * (u - z) * w * du;
                        }
                    }
                    z + 2.0 * s
                })
                .collect()
        })
    }

    /// 2D normalisation σ·h² (the σ of the module docs times h²).
    #[inline]
    fn norm_h2(self) -> f64 {
        match self {
            Kernel::CubicSpline => 10.0 / (7.0 * PI),
            Kernel::WendlandC2 => 7.0 / (4.0 * PI),
        }
    }

    #[inline]
    pub fn w(self, r: f64, h: f64) -> f64 {
        self.w_inv(r, 1.0 / h)
    }

    /// `W(r, h)` given `1/h`; no division.
    #[inline]
    pub fn w_inv(self, r: f64, inv_h: f64) -> f64 {
        self.w_lanes(r, inv_h)
    }

    /// [`Kernel::w_inv`] over lanes (one formula for the scalar and the vector path).
    #[inline(always)]
    pub fn w_lanes<L: Lanes>(self, r: L, inv_h: L) -> L {
        let q = r * inv_h;
        let s = L::splat(self.norm_h2()) * inv_h * inv_h;
        let (one, two, zero) = (L::splat(1.0), L::splat(2.0), L::splat(0.0));
        match self {
            Kernel::CubicSpline => pick!(
                L,
                q.lt(one),
                s * (one - L::splat(1.5) * q * q + L::splat(0.75) * q * q * q),
                {
                    let t = two - q;
                    L::select(q.lt(two), s * L::splat(0.25) * t * t * t, zero)
                }
            ),
            Kernel::WendlandC2 => {
                let t = one - L::splat(0.5) * q;
                L::select(q.lt(two), s * t * t * t * t * (two * q + one), zero)
            }
        }
    }

    /// `(dW/dr)/r`, so that `∇_i W_ij = (x_i − x_j)·dw_over_r`.
    #[inline]
    pub fn dw_over_r(self, r: f64, h: f64) -> f64 {
        self.dw_over_r_inv(r, 1.0 / h)
    }

    /// `(dW/dr)/r` given `1/h`: one division (by r, outer cubic-spline branch only).
    #[inline]
    pub fn dw_over_r_inv(self, r: f64, inv_h: f64) -> f64 {
        self.dw_over_r_lanes(r, inv_h)
    }

    /// [`Kernel::dw_over_r_inv`] over lanes.
    #[inline(always)]
    pub fn dw_over_r_lanes<L: Lanes>(self, r: L, inv_h: L) -> L {
        let q = r * inv_h;
        let s = L::splat(self.norm_h2()) * inv_h * inv_h;
        let (one, two, zero) = (L::splat(1.0), L::splat(2.0), L::splat(0.0));
        match self {
            Kernel::CubicSpline => pick!(
                L,
                q.lt(one),
                s * (L::splat(-3.0) + L::splat(2.25) * q) * inv_h * inv_h,
                {
                    let t = two - q;
                    pick!(L, q.lt(two), -s * L::splat(0.75) * t * t * inv_h / r, zero)
                }
            ),
            Kernel::WendlandC2 => {
                let t = one - L::splat(0.5) * q;
                L::select(
                    q.lt(two),
                    L::splat(-5.0) * s * t * t * t * inv_h * inv_h,
                    zero,
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(k: Kernel, h: f64) -> f64 {
        // Midpoint rule on a fine lattice covering the support.
        let n = 800;
        let d = 4.0 * h / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -2.0 * h + (i as f64 + 0.5) * d;
                let y = -2.0 * h + (j as f64 + 0.5) * d;
                s += k.w((x * x + y * y).sqrt(), h) * d * d;
            }
        }
        s
    }

    #[test]
    fn kernels_are_normalised_in_2d() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let s = integrate(k, 0.7);
            assert!((s - 1.0).abs() < 1e-4, "{k:?}: ∫W = {s}");
        }
    }

    /// The tabulated smoothed radius against a direct 2D quadrature of `∫∫ |x′| W(x − x′)`
    /// (midpoint rule, 400² cells over the support), to 1e-3 of h; r̃ = r from 2h, r̃ ≥ r and
    /// increasing inside.
    #[test]
    fn smoothed_radius_is_the_kernel_mean_of_the_distance_from_the_axis() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let h = 0.3;
            for z in [0.0, 0.3, 1.0, 1.7] {
                let r = z * h;
                let n = 400;
                let d = 4.0 * h / n as f64;
                let mut s = 0.0;
                for a in 0..n {
                    for b in 0..n {
                        let (u, v) = (
                            -2.0 * h + (a as f64 + 0.5) * d,
                            -2.0 * h + (b as f64 + 0.5) * d,
                        );
                        s += (r - u).abs() * k.w(u.hypot(v), h) * d * d;
                    }
                }
                let t = k.smoothed_radius(r, h);
                assert!(
                    (t - s).abs() < 1e-3 * h,
                    "{k:?} r/h {z}: table {t}, quadrature {s}"
                );
                assert!(t >= r);
            }
            assert_eq!(k.smoothed_radius(2.0 * h, h), 2.0 * h);
            assert_eq!(k.smoothed_radius(5.0 * h, h), 5.0 * h);
            let mut last = 0.0;
            for i in 0..=40 {
                let t = k.smoothed_radius(0.05 * i as f64 * h, h);
                assert!(t > last, "not increasing at r/h {}", 0.05 * i as f64);
                last = t;
            }
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let h = 1.3;
            for &r in &[0.1, 0.5, 0.99, 1.01, 1.5, 1.99] {
                let e = 1e-6;
                let fd = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
                let an = k.dw_over_r(r, h) * r;
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{k:?} r={r}: {fd} vs {an}"
                );
            }
            assert_eq!(k.w(2.0 * h, h), 0.0);
        }
    }
}
