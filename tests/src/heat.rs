//! Exact solutions of the heat equation `dT/dt = D d2T/dx2` for conduction tests, and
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
}
