//! An independent reference for the constant-volume adiabatic explosion of Tarver's
//! 3-step HMX model: the same rates written out again from the kinetics parameters
//! (not through `physics::materials::reaction`) and integrated by an explicit adaptive
//! Dormand-Prince 5(4) method (Dormand & Prince, J. Comput. Appl. Math. 6 (1980) 19;
//! the tableau of Hairer, Norsett & Wanner, "Solving Ordinary Differential Equations
//! I", 2nd ed., table 5.2) with tight tolerances, instead of the module's implicit
//! Rosenbrock method.
//!
//! Model (McGuire & Tarver 1981; Tarver, Chidester & Nichols 1996), mass fractions
//! `Y_A..Y_D`, rate constants `k_i = Z_i exp(-E_i / (R T))`:
//!
//! ```text
//! dY_A/dt = -k1 Y_A,  dY_B/dt = k1 Y_A - k2 Y_B,  dY_C/dt = k2 Y_B - k3 Y_C^2,
//! dY_D/dt = k3 Y_C^2,  Cv dT/dt = -(Q1 k1 Y_A + Q2 k2 Y_B + Q3 k3 Y_C^2)
//! ```
//!
//! with heats `Q_i` per mass (positive endothermic). `Y_A` is carried as `ln Y_A`
//! (`d ln Y_A / dt = -k1`): its decay rate, `k1` = 2.5e15 /s at 2000 K, would otherwise
//! bound an explicit method's step long after the HMX is gone. Constants: R =
//! 8.314462618 J/(mol K), 1 cal = 4.184 J (materials.md).

/// Gas constant, J/(mol K).
const R: f64 = 8.314462618;
/// J per cal.
const CAL: f64 = 4.184;

/// One Arrhenius step in the units of Tarver's table.
#[derive(Clone, Copy, Debug)]
pub struct Step {
    pub ln_z: f64,
    pub activation_kcal_per_mol: f64,
    pub heat_cal_per_g: f64,
}

impl Step {
    fn k(&self, t: f64) -> f64 {
        (self.ln_z - self.activation_kcal_per_mol * 1000.0 * CAL / (R * t)).exp()
    }

    /// Heat of reaction, J/kg (positive endothermic): cal/g * 4.184 J/cal * 1000 g/kg.
    pub fn heat(&self) -> f64 {
        self.heat_cal_per_g * CAL * 1000.0
    }
}

/// The three steps and a constant specific heat.
#[derive(Clone, Copy, Debug)]
pub struct Explosion {
    pub steps: [Step; 3],
    /// J/(kg K).
    pub cv: f64,
}

/// What the reference integration found.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    /// Time at which T first reaches the target, s.
    pub time: f64,
    /// Accepted steps.
    pub steps: usize,
}

// Dormand-Prince 5(4) tableau (the system is autonomous: the nodes `c` are not needed).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// The embedded fourth-order weights (the fifth-order ones are the last row of `A`,
/// first same as last).
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// The next step over this one from the scaled error norm (safety 0.9, exponent 1/5
/// of the fourth-order error estimate, within a factor 5 either way).
fn step_factor(err: f64) -> f64 {
    if err == 0.0 {
        5.0
    } else {
        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
    }
}

/// State `(ln Y_A, Y_B, Y_C, Y_D, T)`.
type State = [f64; 5];

impl Explosion {
    fn rhs(&self, s: &State) -> State {
        let t = s[4];
        let [k1, k2, k3] = [self.steps[0].k(t), self.steps[1].k(t), self.steps[2].k(t)];
        let ya = s[0].exp();
        let (yb, yc) = (s[1].max(0.0), s[2].max(0.0));
        let (r1, r2, r3) = (k1 * ya, k2 * yb, k3 * yc * yc);
        let q = -(self.steps[0].heat() * r1 + self.steps[1].heat() * r2 + self.steps[2].heat() * r3);
        [-k1, r1 - r2, r2 - r3, r3, q / self.cv]
    }

    /// One Dormand-Prince step of `h` from `s`: the fifth-order solution and the
    /// scaled error norm.
    fn step(&self, s: &State, h: f64, rtol: f64, atol: f64) -> (State, f64) {
        let mut k = [[0.0; 5]; 7];
        k[0] = self.rhs(s);
        for stage in 1..7 {
            let mut y = *s;
            for (j, kj) in k.iter().enumerate().take(stage) {
                for n in 0..5 {
                    y[n] += h * A[stage][j] * kj[n];
                }
            }
            k[stage] = self.rhs(&y);
        }
        let mut y5 = *s;
        let mut err: f64 = 0.0;
        for n in 0..5 {
            let (mut d5, mut d4) = (0.0, 0.0);
            for stage in 0..7 {
                d5 += A[6].get(stage).copied().unwrap_or(0.0) * k[stage][n];
                d4 += B4[stage] * k[stage][n];
            }
            y5[n] += h * d5;
            // ln Y_A is measured in absolute terms (an error of 1e-10 in ln Y_A is a
            // relative error of 1e-10 in Y_A).
            let scale = if n == 0 {
                rtol
            } else {
                atol + rtol * s[n].abs().max(y5[n].abs())
            };
            err = err.max((h * (d5 - d4) / scale).abs());
        }
        (y5, err)
    }

    /// The time at which the temperature first reaches `target` from pure HMX at `t0`,
    /// with relative tolerance `rtol` (absolute `1e-3 rtol` on the mass fractions). The
    /// crossing step is located by bisection on the length of one step from its start.
    pub fn time_to(&self, t0: f64, target: f64, rtol: f64) -> Crossing {
        let atol = 1e-3 * rtol;
        let mut s: State = [0.0, 0.0, 0.0, 0.0, t0];
        let mut t = 0.0;
        let mut h = 1e-15;
        let mut steps = 0;
        loop {
            assert!(
                steps < 50_000_000,
                "the reference integration does not reach {target} K"
            );
            let (y, err) = self.step(&s, h, rtol, atol);
            if err <= 1.0 {
                if y[4] >= target {
                    // Bisection on the step length: T rises monotonically through the
                    // crossing within one accepted step.
                    let (mut lo, mut hi) = (0.0, h);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if self.step(&s, mid, rtol, atol).0[4] >= target {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    return Crossing {
                        time: t + 0.5 * (lo + hi),
                        steps,
                    };
                }
                s = y;
                t += h;
                steps += 1;
            }
            let factor = step_factor(err);
            h *= factor;
        }
    }

    /// Advances `(Y_A, Y_B, Y_C, Y_D, T)` by `dt` at constant volume with the adaptive
    /// Dormand-Prince method (relative tolerance `rtol`, absolute `1e-3 rtol` on the
    /// mass fractions), starting with the trial step `*h` and leaving the last
    /// accepted one there for the next call. `Y_A` is carried as its logarithm inside
    /// (floored at `exp(-700)`).
    pub fn advance(&self, y: [f64; 5], dt: f64, rtol: f64, h: &mut f64) -> [f64; 5] {
        let atol = 1e-3 * rtol;
        let mut s: State = [y[0].max(1e-300).ln().max(-700.0), y[1], y[2], y[3], y[4]];
        let mut t = 0.0;
        let mut steps = 0usize;
        while t < dt {
            assert!(steps < 10_000_000, "the reference chemistry does not advance");
            let step = h.min(dt - t);
            let (next, err) = self.step(&s, step, rtol, atol);
            if err <= 1.0 {
                s = next;
                s[0] = s[0].max(-700.0);
                t += step;
                steps += 1;
            }
            let factor = step_factor(err);
            // A step shortened to land on `dt` and accepted leaves the trial step as it was.
            if !(err <= 1.0 && step < *h) {
                *h = step * factor;
            }
        }
        [s[0].exp(), s[1], s[2], s[3], s[4]]
    }

    /// The temperature after complete reaction to D from `t0` (constant Cv):
    /// `T0 - (Q1 + Q2 + Q3) / Cv`.
    pub fn complete_reaction_temperature(&self, t0: f64) -> f64 {
        t0 - self.steps.iter().map(Step::heat).sum::<f64>() / self.cv
    }

    /// Species enthalpies relative to A, J/kg: 0, Q1, Q1 + Q2, Q1 + Q2 + Q3.
    pub fn enthalpies(&self) -> [f64; 4] {
        let q = self.steps.map(|s| s.heat());
        [0.0, q[0], q[0] + q[1], q[0] + q[1] + q[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integrator is fifth order: on `y' = -y` one step of `h` errs by
    /// `~h^6 / 720`, and halving `h` divides the error by about 64.
    #[test]
    fn dormand_prince_is_fifth_order_on_linear_decay() {
        // With the rates zero (huge activation energy) only T is constant; test the
        // tableau through a model whose first step is a pure decay at a fixed T.
        let e = Explosion {
            steps: [
                Step {
                    ln_z: 0.0,
                    activation_kcal_per_mol: 0.0,
                    heat_cal_per_g: 0.0,
                },
                Step {
                    ln_z: 0.0,
                    activation_kcal_per_mol: 1e9,
                    heat_cal_per_g: 0.0,
                },
                Step {
                    ln_z: 0.0,
                    activation_kcal_per_mol: 1e9,
                    heat_cal_per_g: 0.0,
                },
            ],
            cv: 1.0,
        };
        // k1 = 1: Y_B = 1 - e^-t exactly.
        let errors: Vec<f64> = [0.2, 0.1]
            .iter()
            .map(|&h| {
                let (y, _) = e.step(&[0.0, 0.0, 0.0, 0.0, 1000.0], h, 1e-6, 1e-9);
                (y[1] - (1.0 - (-h).exp())).abs()
            })
            .collect();
        let order = (errors[0] / errors[1]).log2();
        assert!(order > 5.5 && order < 6.5, "local order {order} (errors {errors:?})");
    }
}
