//! Isochoric specific heat: constant, or the Debye-like rational form of eqs.
//! S2.12-S2.13 with an optional floor (Table S1: HMX uses `max(f(T), 967.571)`).

use serde::{Deserialize, Serialize};

use crate::materials::eos::{non_negative, positive};
use crate::materials::error::InvalidParameter;
use crate::materials::numerics::{brent, gauss_legendre};

/// Which volume divides `b (V0 - V)` in the Debye temperature (eq. S2.13).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DebyeExponent {
    /// `exp[b (V0 - V)/V]`, eq. S2.13 as printed in the paper.
    CurrentVolume,
    /// `exp[b (V0 - V)/V0] = exp[b (1 - V/V0)]`, Menikoff's form, consistent with
    /// `Gamma = a + b V/V0`; the published HMX coefficients are in this form.
    ReferenceVolume,
}

/// `Cv = y^3 / (c0 + c1 y + c2 y^2 + c3 y^3)`, `y = T / theta(V)` (eq. S2.12),
/// `theta(V) = theta0 (V0/V)^a exp[b (V0 - V)/V_*]` (eq. S2.13), optionally bounded
/// below by `floor`. The coefficients are in SI: `c_i` in kg K / J, so `1/c3` is the
/// high-temperature (classical) limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DebyeSpecificHeat {
    /// Reference density `1/V0` of the fit, kg/m^3.
    pub rho0: f64,
    /// Debye temperature at `V0`, K.
    pub theta0: f64,
    pub a: f64,
    pub b: f64,
    pub exponent: DebyeExponent,
    pub c0: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    /// Lower bound on `Cv`, J/(kg K).
    #[serde(default)]
    pub floor: Option<f64>,
}

impl DebyeSpecificHeat {
    fn validate(&self) -> Result<(), InvalidParameter> {
        positive("rho0", self.rho0)?;
        positive("theta0", self.theta0)?;
        for (name, v) in [("c0", self.c0), ("c1", self.c1), ("c2", self.c2)] {
            non_negative(name, v)?;
        }
        positive("c3", self.c3)?;
        if !self.a.is_finite() || !self.b.is_finite() {
            return Err(InvalidParameter::new("a", "a and b must be finite"));
        }
        if let Some(floor) = self.floor {
            positive("floor", floor)?;
        }
        Ok(())
    }

    /// Debye temperature `theta(V)` at density `rho`, K.
    pub fn theta(&self, rho: f64) -> f64 {
        let ratio = rho / self.rho0; // V0/V
        let g = match self.exponent {
            DebyeExponent::CurrentVolume => ratio - 1.0,
            DebyeExponent::ReferenceVolume => 1.0 - 1.0 / ratio,
        };
        self.theta0 * ratio.powf(self.a) * (self.b * g).exp()
    }

    /// `Cv` at `temperature` where the Debye temperature is `theta`, the floor applied.
    fn cv_at(&self, temperature: f64, theta: f64) -> f64 {
        let f = self.rational(temperature / theta);
        self.floor.map_or(f, |floor| f.max(floor))
    }

    /// The rational form `f(y)` without the floor, J/(kg K).
    pub fn rational(&self, y: f64) -> f64 {
        if y <= 0.0 {
            return 0.0;
        }
        let z = 1.0 / y;
        1.0 / (self.c3 + z * (self.c2 + z * (self.c1 + z * self.c0)))
    }

    /// `d f / d y`.
    fn rational_derivative(&self, y: f64) -> f64 {
        if y <= 0.0 {
            return 0.0;
        }
        let p = self.c0 + y * (self.c1 + y * (self.c2 + y * self.c3));
        let dp = self.c1 + y * (2.0 * self.c2 + 3.0 * y * self.c3);
        (3.0 * y * y * p - y * y * y * dp) / (p * p)
    }

    /// Temperature above which `f(T/theta)` exceeds the floor (f is increasing), or
    /// `None` when there is no floor; `Some(INFINITY)` if the floor is never reached.
    fn floor_crossing(&self, theta: f64) -> Option<f64> {
        let floor = self.floor?;
        if floor * self.c3 >= 1.0 {
            return Some(f64::INFINITY);
        }
        let mut hi = 1.0;
        while self.rational(hi) < floor {
            hi *= 2.0;
        }
        let y = brent(|y| self.rational(y) - floor, 0.0, hi, 1e-14 * hi, 200).ok()?;
        Some(y * theta)
    }

    /// `int_lo^hi f(T/theta) dT` for `0 <= lo <= hi`, on geometric panels (smooth in
    /// `log T`), 8-point Gauss-Legendre each.
    fn rational_integral(&self, lo: f64, hi: f64, theta: f64) -> f64 {
        if hi <= lo {
            return 0.0;
        }
        let f = |t: f64| self.rational(t / theta);
        let mut total = 0.0;
        let mut upper = hi;
        for _ in 0..60 {
            let lower = 0.5 * upper;
            if lower <= lo {
                break;
            }
            total += gauss_legendre(f, lower, upper, 1);
            upper = lower;
        }
        total + gauss_legendre(f, lo, upper, 1)
    }
}

/// Isochoric specific heat model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SpecificHeat {
    /// Constant `Cv`, J/(kg K).
    Constant(f64),
    /// Eqs. S2.12-S2.13.
    Debye(DebyeSpecificHeat),
}

impl SpecificHeat {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        match self {
            SpecificHeat::Constant(cv) => positive("Constant", *cv),
            SpecificHeat::Debye(d) => d.validate(),
        }
    }

    /// `Cv(T, rho)`, J/(kg K).
    pub fn cv(&self, temperature: f64, rho: f64) -> f64 {
        match self {
            SpecificHeat::Constant(cv) => *cv,
            SpecificHeat::Debye(d) => d.cv_at(temperature, d.theta(rho)),
        }
    }

    /// `dCv/dT` at fixed density (zero where the floor is active).
    pub fn dcv_dt(&self, temperature: f64, rho: f64) -> f64 {
        match self {
            SpecificHeat::Constant(_) => 0.0,
            SpecificHeat::Debye(d) => {
                let theta = d.theta(rho);
                let y = temperature / theta;
                if d.floor.is_some_and(|floor| d.rational(y) <= floor) {
                    0.0
                } else {
                    d.rational_derivative(y) / theta
                }
            }
        }
    }

    /// `int_{from}^{to} Cv(T, rho) dT` (negative when `to < from`), J/kg.
    pub fn integral(&self, from: f64, to: f64, rho: f64) -> f64 {
        match self {
            SpecificHeat::Constant(cv) => cv * (to - from),
            SpecificHeat::Debye(d) => DebyeAtDensity::new(d, rho).integral(from, to),
        }
    }

    /// The temperature `T >= 0` with `int_{t_ref}^{T} Cv dT = energy`.
    pub fn invert(&self, t_ref: f64, energy: f64, rho: f64) -> f64 {
        match self {
            SpecificHeat::Constant(cv) => (t_ref + energy / cv).max(0.0),
            SpecificHeat::Debye(d) => DebyeAtDensity::new(d, rho).invert(t_ref, energy),
        }
    }
}

/// A Debye specific heat at one density: its Debye temperature and the temperature at
/// which it leaves its floor, found once for the several integrals that an inversion
/// takes (each a root find and a `powf` and `exp` otherwise).
struct DebyeAtDensity<'a> {
    d: &'a DebyeSpecificHeat,
    theta: f64,
    /// The floor and the temperature below which it holds, when there is a floor.
    floor: Option<(f64, f64)>,
}

impl<'a> DebyeAtDensity<'a> {
    fn new(d: &'a DebyeSpecificHeat, rho: f64) -> Self {
        let theta = d.theta(rho);
        let floor = d.floor.zip(d.floor_crossing(theta));
        DebyeAtDensity { d, theta, floor }
    }

    fn cv(&self, temperature: f64) -> f64 {
        self.d.cv_at(temperature, self.theta)
    }

    /// `int_{from}^{to} Cv dT` (negative when `to < from`), J/kg.
    fn integral(&self, from: f64, to: f64) -> f64 {
        let (lo, hi, sign) = if to >= from {
            (from.max(0.0), to.max(0.0), 1.0)
        } else {
            (to.max(0.0), from.max(0.0), -1.0)
        };
        let value = match self.floor {
            Some((floor, t_star)) => {
                let floor_part = floor * (hi.min(t_star) - lo).max(0.0);
                floor_part + self.d.rational_integral(lo.max(t_star), hi, self.theta)
            }
            None => self.d.rational_integral(lo, hi, self.theta),
        };
        sign * value
    }

    /// The temperature `T >= 0` with `int_{t_ref}^{T} Cv dT = energy`.
    fn invert(&self, t_ref: f64, energy: f64) -> f64 {
        // Energy of absolute zero: below it there is no temperature.
        let e_zero = self.integral(t_ref, 0.0);
        if energy <= e_zero {
            return 0.0;
        }
        // Newton from the high side converges monotonically because the integral is
        // convex in T (Cv non-decreasing); a bisection bracket guards the steps.
        let cv_ref = self.cv(t_ref).max(1e-300);
        let mut lo = 0.0;
        let mut hi = t_ref.max(1.0);
        while self.integral(t_ref, hi) < energy {
            hi *= 2.0;
            if hi > 1e9 {
                return hi;
            }
        }
        let mut t = (t_ref + energy / cv_ref).clamp(lo, hi);
        for _ in 0..100 {
            let residual = self.integral(t_ref, t) - energy;
            if residual > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let mut next = t - residual / self.cv(t);
            if !(next > lo && next < hi && next.is_finite()) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() <= 1e-12 * t.max(1.0) {
                return next;
            }
            t = next;
        }
        t
    }
}
