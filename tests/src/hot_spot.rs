//! An independent reference for a 1-D (slab) hot spot in reacting, conducting HMX: the
//! reaction-diffusion system at constant density
//!
//! ```text
//! rho Cv dT/dt = d/dx (chi(T, Y) dT/dx) - rho (Q1 r1 + Q2 r2 + Q3 r3),
//! dY/dt = Tarver's species rates (no species diffusion),
//! ```
//!
//! (eq. S1.3 with the heat release of S1.11-S1.12 and no flow; Tarver, Chidester &
//! Nichols, J. Phys. Chem. 100 (1996) 5794, solve the same equations for their hot
//! spots) on `0 < x < L`, symmetric at `x = 0` (zero flux) and insulated at `x = L`,
//! hot (`T_hs`) for `x < w` and cold (`T0`) beyond; or the same in a cylinder's radius
//! (`(1/r) d/dr (r chi dT/dr)`, hot for `r < w`). Constant density: the model the
//! module is compared with has no thermal pressure (see `tests/tests/hot_spot.rs`).
//!
//! Method of lines on a uniform grid of its own, split by Strang (diffusion half step,
//! chemistry full step, diffusion half step):
//! - diffusion: Crank-Nicolson, the conductivity frozen over the half step at each
//!   face's mean temperature and mean mass fractions (the module takes the mean of the
//!   two cells' conductivities instead), a tridiagonal solve (Thomas algorithm);
//! - chemistry: per cell, the adaptive explicit Dormand-Prince integration of
//!   [`crate::thermal_explosion::Explosion::advance`] with `ln Y_A` as a variable
//!   (stiff-safe by step control: the fast endothermic first step only shortens its
//!   steps while HMX remains, and `ln Y_A` removes it afterwards), not the module's
//!   Rosenbrock method.
//!
//! The conductivity model (Table S2 mixed by mass fraction) is the material's own
//! [`Conductivity`], read from the material file like the kinetics: it is data, the
//! same in both calculations.

use physics::materials::thermal::Conductivity;

use crate::thermal_explosion::Explosion;

/// The slab problem.
#[derive(Clone, Debug)]
pub struct Slab {
    pub chemistry: Explosion,
    pub conductivity: Conductivity,
    /// kg/m^3.
    pub density: f64,
    /// Hot-spot half-width `w`, m.
    pub half_width: f64,
    /// Domain length `L`, m.
    pub length: f64,
    /// Cold temperature, K.
    pub cold: f64,
    pub cells: usize,
    /// Relative tolerance of the chemistry.
    pub rtol: f64,
    /// `false`: a slab (x); `true`: a cylinder (r, the hot spot `r < w`), where the
    /// finite-volume faces have area `r_f` and the cells volume `r_i dr` per radian.
    pub cylindrical: bool,
}

/// What a run gave.
#[derive(Clone, Debug)]
pub struct History {
    /// Time at which the peak temperature first passed the ignition temperature, s.
    pub ignition: Option<f64>,
    /// Peak temperature at the end (or at ignition), K.
    pub final_peak: f64,
    /// `(time, peak temperature)` after every step.
    pub peaks: Vec<(f64, f64)>,
}

impl Slab {
    /// Runs from `hot` K to `final_time` with steps `dt`, stopping when the peak
    /// passes `ignition` K.
    pub fn run(&self, hot: f64, final_time: f64, dt: f64, ignition: f64) -> History {
        let n = self.cells;
        let dx = self.length / n as f64;
        let rho_cv = self.density * self.chemistry.cv;
        // (Y_A, Y_B, Y_C, Y_D, T) per cell; hot where the centre is inside w.
        let mut cells: Vec<[f64; 5]> = (0..n)
            .map(|i| {
                let x = (i as f64 + 0.5) * dx;
                [1.0, 0.0, 0.0, 0.0, if x < self.half_width { hot } else { self.cold }]
            })
            .collect();
        let mut trial = vec![1e-15; n];
        let steps = (final_time / dt).ceil() as usize;
        let dt = final_time / steps as f64;
        let mut peaks = Vec::with_capacity(steps);
        for step in 1..=steps {
            self.diffuse(&mut cells, 0.5 * dt, dx, rho_cv);
            for (c, h) in cells.iter_mut().zip(trial.iter_mut()) {
                *c = self.chemistry.advance(*c, dt, self.rtol, h);
            }
            self.diffuse(&mut cells, 0.5 * dt, dx, rho_cv);
            let peak = cells.iter().map(|c| c[4]).fold(f64::MIN, f64::max);
            let t = step as f64 * dt;
            peaks.push((t, peak));
            if peak >= ignition {
                return History {
                    ignition: Some(t),
                    final_peak: peak,
                    peaks,
                };
            }
        }
        History {
            ignition: None,
            final_peak: peaks.last().map_or(hot, |p| p.1),
            peaks,
        }
    }

    /// One Crank-Nicolson step of `tau` of `rho Cv T_t = (chi T_x)_x`, zero flux at both
    /// ends.
    fn diffuse(&self, cells: &mut [[f64; 5]], tau: f64, dx: f64, rho_cv: f64) {
        let n = cells.len();
        // r_f = chi_f tau / (rho Cv dx^2) on the n - 1 inner faces.
        let r: Vec<f64> = cells
            .windows(2)
            .map(|w| {
                let t = 0.5 * (w[0][4] + w[1][4]);
                let y: [f64; 4] = std::array::from_fn(|j| 0.5 * (w[0][j] + w[1][j]));
                self.conductivity.mixture(t, &y) * tau / (rho_cv * dx * dx)
            })
            .collect();
        // Cylinder: the flux through face i + 1/2 (at r = (i + 1) dx) over the volume of
        // cell i (centre (i + 1/2) dx), both per dx: factor (i + 1) / (i + 1/2) on the
        // right face of cell i and i / (i + 1/2) on its left.
        let geometry = |face: usize, cell: usize| {
            if self.cylindrical {
                face as f64 / (cell as f64 + 0.5)
            } else {
                1.0
            }
        };
        let left = |i: usize| if i == 0 { 0.0 } else { r[i - 1] * geometry(i, i) };
        let right = |i: usize| if i + 1 == n { 0.0 } else { r[i] * geometry(i + 1, i) };
        let t: Vec<f64> = cells.iter().map(|c| c[4]).collect();
        // Sub-, main and super-diagonal and right-hand side.
        let a: Vec<f64> = (0..n).map(|i| -0.5 * left(i)).collect();
        let b: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * (left(i) + right(i))).collect();
        let c: Vec<f64> = (0..n).map(|i| -0.5 * right(i)).collect();
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let mut v = t[i];
                if i > 0 {
                    v += 0.5 * left(i) * (t[i - 1] - t[i]);
                }
                if i + 1 < n {
                    v += 0.5 * right(i) * (t[i + 1] - t[i]);
                }
                v
            })
            .collect();
        for (cell, v) in cells.iter_mut().zip(thomas(&a, &b, &c, &d)) {
            cell[4] = v;
        }
    }

    /// Bisection on the hot-spot temperature between `lo` (must quench) and `hi` (must
    /// ignite) to `tolerance` K: the bracket `(quenches, ignites)`.
    pub fn critical(
        &self,
        mut lo: f64,
        mut hi: f64,
        tolerance: f64,
        final_time: f64,
        dt: f64,
        ignition: f64,
    ) -> (f64, f64) {
        assert!(
            self.run(lo, final_time, dt, ignition).ignition.is_none(),
            "{lo} K ignites"
        );
        assert!(
            self.run(hi, final_time, dt, ignition).ignition.is_some(),
            "{hi} K does not ignite"
        );
        while hi - lo > tolerance {
            let mid = 0.5 * (lo + hi);
            if self.run(mid, final_time, dt, ignition).ignition.is_some() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        (lo, hi)
    }
}

/// Thomas algorithm for a tridiagonal system (diagonally dominant here).
fn thomas(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    cp[0] = c[0] / b[0];
    dp[0] = d[0] / b[0];
    for i in 1..n {
        let m = b[i] - a[i] * cp[i - 1];
        cp[i] = c[i] / m;
        dp[i] = (d[i] - a[i] * dp[i - 1]) / m;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The diffusion alone conserves the heat and relaxes to the mean: zero-flux
    /// boundaries, constant conductivity.
    #[test]
    fn diffusion_conserves_heat() {
        let slab = Slab {
            chemistry: Explosion {
                steps: [crate::thermal_explosion::Step {
                    ln_z: 0.0,
                    activation_kcal_per_mol: 1e9,
                    heat_cal_per_g: 0.0,
                }; 3],
                cv: 1000.0,
            },
            conductivity: Conductivity::Constant(1.0),
            density: 1000.0,
            half_width: 0.25,
            length: 1.0,
            cold: 300.0,
            cells: 40,
            rtol: 1e-8,
            cylindrical: false,
        };
        let mut cells: Vec<[f64; 5]> = (0..40)
            .map(|i| [1.0, 0.0, 0.0, 0.0, if i < 10 { 400.0 } else { 300.0 }])
            .collect();
        for _ in 0..2000 {
            slab.diffuse(&mut cells, 1000.0, 1.0 / 40.0, 1e6);
        }
        let mean = cells.iter().map(|c| c[4]).sum::<f64>() / 40.0;
        assert!((mean - 325.0).abs() < 1e-9, "mean {mean}");
        for c in &cells {
            assert!((c[4] - 325.0).abs() < 1e-3, "not relaxed: {}", c[4]);
        }
    }
}
