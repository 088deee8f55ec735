//! Exact solutions of the heat equation `dT/dt = D lap T` for conduction tests, and
//! the error function they need (not in Rust's standard library).

use std::f64::consts::PI;

/// `erf(x)`: the Maclaurin series `2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1))` for
/// `|x| <= 2.5` (largest term about 16, so rounding stays near 1e-15), else
/// `1 - erfc(x)` from the continued fraction `erfc(x) = e^(-x^2) / sqrt(pi) /
/// (x + (1/2) / (x + 1 / (x + (3/2) / (x + ...))))` (Abramowitz & Stegun 7.1.14),
/// evaluated from 80 levels down.
pub fn erf(x: f64) -> f64 {
    if x < 0.0 {
        return -erf(-x);
    }
    if x <= 2.5 {
        let x2 = x * x;
        let (mut term, mut sum) = (x, x);
        for n in 1..200 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        return 2.0 / PI.sqrt() * sum;
    }
    let mut t = x;
    for n in (1..=80).rev() {
        t = x + 0.5 * n as f64 / t;
    }
    1.0 - (-x * x).exp() / (PI.sqrt() * t)
}

/// A hot interval `[lo, hi]` at `inside` in a periodic domain of length `length` at
/// `outside` at t = 0, diffusing with diffusivity `diffusivity`: by superposition of
/// the periodic images of the infinite-domain solution
/// `T = outside + (inside - outside)/2 [erf((x - lo)/s) - erf((x - hi)/s)]`,
/// `s = 2 sqrt(D t)`.
#[derive(Clone, Copy, Debug)]
pub struct PeriodicSlab {
    pub lo: f64,
    pub hi: f64,
    pub length: f64,
    pub inside: f64,
    pub outside: f64,
    pub diffusivity: f64,
}

impl PeriodicSlab {
    /// The mean of `T(., t)` over `[a, b]` (exact: `int erf(u) du = u erf(u) +
    /// e^(-u^2) / sqrt(pi)`), `t > 0`.
    pub fn cell_average(&self, a: f64, b: f64, t: f64) -> f64 {
        let s = 2.0 * (self.diffusivity * t).sqrt();
        let g = |u: f64| u * erf(u) + (-u * u).exp() / PI.sqrt();
        // Mean over [a, b] of erf((x - c)/s).
        let mean_erf = |c: f64| s * (g((b - c) / s) - g((a - c) / s)) / (b - a);
        let mut sum = 0.0;
        for image in -3..=3 {
            let shift = image as f64 * self.length;
            sum += mean_erf(self.lo + shift) - mean_erf(self.hi + shift);
        }
        self.outside + 0.5 * (self.inside - self.outside) * sum
    }
}

/// A Gaussian hot spot `base + amplitude e^(-|x - c|^2 / w^2)` in `lengths.len()`
/// dimensions at t = 0, periodic with period `lengths[d]` on each axis, diffusing with
/// diffusivity `diffusivity`: `T = base + amplitude (w^2 / s^2)^(d/2) prod_d
/// e^(-(x_d - c_d)^2 / s^2)` with `s^2 = w^2 + 4 D t`, summed over periodic images.
/// The profile is a product over axes, so its cell average is the product of 1-D means.
#[derive(Clone, Debug)]
pub struct PeriodicGaussian {
    pub center: Vec<f64>,
    pub width: f64,
    pub amplitude: f64,
    pub base: f64,
    pub lengths: Vec<f64>,
    pub diffusivity: f64,
}

impl PeriodicGaussian {
    /// The mean of `T(., t)` over the cell `[lo_d, hi_d]` of each axis, `t >= 0`.
    pub fn cell_average(&self, lo: &[f64], hi: &[f64], t: f64) -> f64 {
        let s2 = self.width * self.width + 4.0 * self.diffusivity * t;
        let s = s2.sqrt();
        let mut product = self.amplitude;
        for d in 0..self.lengths.len() {
            let (a, b) = (lo[d], hi[d]);
            // Mean over [a, b] of e^(-(x - c)^2 / s^2), c over the images, with the
            // amplitude factor w / s of this axis.
            let mut mean = 0.0;
            for image in -3..=3 {
                let c = self.center[d] + image as f64 * self.lengths[d];
                mean += 0.5 * PI.sqrt() * s * (erf((b - c) / s) - erf((a - c) / s)) / (b - a);
            }
            product *= self.width / s * mean;
        }
        self.base + product
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of erf from Abramowitz & Stegun table 7.1 (and erfc(3), erfc(4)).
    #[test]
    fn erf_matches_tabulated_values() {
        for (x, want) in [
            (0.1, 0.1124629160182849),
            (0.5, 0.5204998778130465),
            (1.0, 0.8427007929497149),
            (2.0, 0.9953222650189527),
            (2.5, 0.999593047982555),
        ] {
            assert!((erf(x) - want).abs() < 1e-14, "erf({x}) = {} vs {want}", erf(x));
            assert!((erf(-x) + want).abs() < 1e-14);
        }
        for (x, erfc) in [(3.0, 2.209049699858544e-5), (4.0, 1.541725790028002e-8)] {
            assert!(((1.0 - erf(x)) - erfc).abs() < 1e-15, "erfc({x})");
        }
    }

    /// The slab's mean over the whole period is conserved, and a thin cell's average
    /// is the point value.
    #[test]
    fn periodic_slab_conserves_its_heat() {
        let s = PeriodicSlab {
            lo: 0.25,
            hi: 0.75,
            length: 1.0,
            inside: 400.0,
            outside: 300.0,
            diffusivity: 0.01,
        };
        let mean = s.cell_average(0.0, 1.0, 0.5);
        assert!((mean - 350.0).abs() < 1e-10, "{mean}");
        let at_centre = s.cell_average(0.5 - 1e-7, 0.5 + 1e-7, 1e-4);
        assert!((at_centre - 400.0).abs() < 1e-6, "{at_centre}");
    }

    /// The Gaussian's excess heat, `amplitude (sqrt(pi) w)^d` on an unbounded domain,
    /// stays as it spreads, and a thin cell at the centre holds the decayed peak
    /// `amplitude (w^2 / s^2)^(d/2)`.
    #[test]
    fn periodic_gaussian_conserves_its_heat_and_decays_at_the_centre() {
        for dim in [1usize, 2] {
            let g = PeriodicGaussian {
                center: vec![0.5; dim],
                width: 0.05,
                amplitude: 100.0,
                base: 300.0,
                lengths: vec![1.0; dim],
                diffusivity: 0.01,
            };
            for t in [0.0, 0.1] {
                let excess = g.cell_average(&vec![0.0; dim], &vec![1.0; dim], t) - 300.0;
                let want = 100.0 * (PI.sqrt() * 0.05f64).powi(dim as i32);
                assert!(
                    (excess - want).abs() < 1e-12 * want,
                    "{dim}-D at {t}: {excess} vs {want}"
                );
            }
            let t = 0.01;
            let s2 = 0.05f64.powi(2) + 4.0 * 0.01 * t;
            let peak = g.cell_average(&vec![0.5 - 1e-7; dim], &vec![0.5 + 1e-7; dim], t) - 300.0;
            let want = 100.0 * (0.05f64.powi(2) / s2).powf(dim as f64 / 2.0);
            assert!((peak - want).abs() < 1e-6, "{dim}-D peak {peak} vs {want}");
        }
    }
}
