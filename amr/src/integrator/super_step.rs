//! RKL2 super-time-stepping of a level's diffusion operator (Meyer, Balsara & Aslam,
//! "A stabilized Runge-Kutta-Legendre method for explicit super-time-stepping of
//! parabolic and mixed equations", J. Comput. Phys. 257, 2014, 594-626).
//!
//! An explicit step of a diffusion operator `M` is stable only for `dt` up to its
//! forward-Euler limit `dt_e`, which shrinks with the square of the cell size. RKL2 takes
//! a step `tau` in `s` stages, stable for `tau <= dt_e (s^2 + s - 2) / 4`, second order:
//!
//! - `Y_0 = u`, `Y_1 = Y_0 + mu~_1 tau M(Y_0)`,
//! - `Y_j = mu_j Y_{j-1} + nu_j Y_{j-2} + (1 - mu_j - nu_j) Y_0 + mu~_j tau M(Y_{j-1})
//!   + gamma~_j tau M(Y_0)` for `j = 2..s`, and `u(t + tau) = Y_s`,
//!
//! with `b_0 = b_1 = b_2 = 1/3`, `b_j = (j^2 + j - 2) / (2 j (j + 1))`, `a_j = 1 - b_j`,
//! `w_1 = 4 / (s^2 + s - 2)`, `mu~_1 = b_1 w_1`, `mu_j = (2j - 1)/j b_j / b_{j-1}`,
//! `nu_j = -(j - 1)/j b_j / b_{j-2}`, `mu~_j = mu_j w_1`, `gamma~_j = -a_{j-1} mu~_j`;
//! `Y_j` approximates the state at `t + c_j tau`, `c_1 = mu~_1`,
//! `c_j = (j^2 + j - 2) / (s^2 + s - 2)`.
//!
//! The update is linear in the stage derivatives, which are flux divergences, so the
//! same recursion applied to the face fluxes gives the fluxes `F_s` with
//! `Y_s = Y_0 - div F_s` exactly: the fluxes the flux registers reflux with.

use super::{first_failure, level_minimum, patch_geometry, StageFill, StepFailure, StepWork};
use crate::flux_register::FinePart;
use crate::level::Level;
use crate::physics::{BadCell, FaceFluxes, PhysicsModule};
use crate::timers::{Phase, PhaseTimers};
use ndarray::{Array4, Zip};
use rayon::prelude::*;

/// The smallest number of RKL2 stages (at least 2) stable for a step `dt` of an
/// operator whose forward-Euler limit is `dt_explicit`: `(s^2 + s - 2) / 4 >= dt /
/// dt_explicit`.
pub fn stages_for(dt: f64, dt_explicit: f64) -> usize {
    let ratio = dt / dt_explicit;
    let mut s = (((4.0 * ratio + 2.25).sqrt() - 0.5).ceil() as usize).max(2);
    // Round-off in the square root must not leave the step a hair outside the bound.
    while ((s * s + s - 2) as f64) < 4.0 * ratio {
        s += 1;
    }
    s
}

/// One stage's weights: `Y_j = mu Y_{j-1} + nu Y_{j-2} + (1 - mu - nu) Y_0 + mu_tilde tau
/// M(Y_{j-1}) + gamma_tilde tau M(Y_0)`, and the time of its input `Y_{j-1}` as a
/// fraction of the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    pub mu: f64,
    pub nu: f64,
    pub mu_tilde: f64,
    pub gamma_tilde: f64,
    pub input_time: f64,
}

/// The `s` stages of RKL2 (see the module documentation). The first is written in the
/// general form with `mu = 1`, `nu = gamma_tilde = 0`.
pub fn stages(s: usize) -> Vec<Stage> {
    assert!(s >= 2, "RKL2 needs at least 2 stages, not {s}");
    let b = |j: usize| {
        if j < 2 {
            1.0 / 3.0
        } else {
            let j = j as f64;
            (j * j + j - 2.0) / (2.0 * j * (j + 1.0))
        }
    };
    let denominator = (s * s + s - 2) as f64;
    let w1 = 4.0 / denominator;
    let time = |j: usize| match j {
        0 => 0.0,
        1 => b(1) * w1,
        _ => (j * j + j - 2) as f64 / denominator,
    };
    (1..=s)
        .map(|j| {
            if j == 1 {
                return Stage {
                    mu: 1.0,
                    nu: 0.0,
                    mu_tilde: b(1) * w1,
                    gamma_tilde: 0.0,
                    input_time: 0.0,
                };
            }
            let jf = j as f64;
            let mu = (2.0 * jf - 1.0) / jf * b(j) / b(j - 1);
            let nu = -(jf - 1.0) / jf * b(j) / b(j - 2);
            let mu_tilde = mu * w1;
            Stage {
                mu,
                nu,
                mu_tilde,
                gamma_tilde: -(1.0 - b(j - 1)) * mu_tilde,
                input_time: time(j - 1),
            }
        })
        .collect()
}

/// One patch's arrays for the super-step: on the valid box, `Y_0`, `M(Y_0)`, `Y_{j-2}`
/// and the stage's derivative; on the faces, `f(Y_0)`, the stage's fluxes, and the
/// accumulated fluxes `F_{j-1}` and `F_{j-2}`.
pub(super) struct DiffusionWork {
    y0: Array4<f64>,
    m0: Array4<f64>,
    y_before: Array4<f64>,
    rhs: Array4<f64>,
    f0: FaceFluxes,
    fluxes: FaceFluxes,
    accumulated: FaceFluxes,
    accumulated_before: FaceFluxes,
}

impl DiffusionWork {
    fn new(valid: &crate::IndexBox, ncomp: usize, dim: usize, slots: usize) -> Self {
        let s = valid.size();
        let cells = || Array4::zeros((ncomp, s[2] as usize, s[1] as usize, s[0] as usize));
        let faces = || FaceFluxes::new(valid, dim, slots);
        DiffusionWork {
            y0: cells(),
            m0: cells(),
            y_before: cells(),
            rhs: cells(),
            f0: faces(),
            fluxes: faces(),
            accumulated: faces(),
            accumulated_before: faces(),
        }
    }
}

/// Integrates the diffusion operator of `physics` over `[time, time + dt]` on `level`
/// with RKL2, when its forward-Euler limit on the level is finite: a ghost fill before
/// every stage (at the time of the stage's input), the step's accumulated fluxes added
/// to each patch's step-integrated fluxes in `work` (for the coarser level's register)
/// and to `parts` (this level's fine parts of the coarser register), and the state
/// checked at the end. Returns the number of stages taken (0 without diffusion).
#[allow(clippy::too_many_arguments)]
pub(super) fn diffuse_level(
    level: &mut Level,
    level_index: usize,
    physics: &dyn PhysicsModule,
    fill: &mut dyn StageFill,
    time: f64,
    dt: f64,
    timers: &mut PhaseTimers,
    work: &mut StepWork,
    parts: &mut [Option<FinePart>],
) -> Result<usize, StepFailure> {
    let limit = level_minimum(level, |p, pg| physics.diffusion_max_dt(p, pg));
    if limit == f64::INFINITY {
        return Ok(0);
    }
    let pg = patch_geometry(level);
    let stage_list = stages(stages_for(dt, limit));
    let (ncomp, slots) = (physics.components().len(), physics.face_slots());
    work.diffusion.resize_with(level.patches.len(), || None);
    for (j, stage) in stage_list.iter().enumerate() {
        let stage_time = time + stage.input_time * dt;
        timers.time(Phase::GhostExchange, || {
            level.gather_exchange();
            fill.prepare(stage_time);
        });
        let fill = &*fill;
        let start = std::time::Instant::now();
        let (patches, exchange, _, local) = level.patches_and_exchange();
        patches
            .par_iter_mut()
            .zip(work.diffusion.par_iter_mut())
            .enumerate()
            .filter(|(i, _)| local(*i))
            .for_each(|(i, (patch, w))| {
                exchange.scatter(i, patch);
                fill.fill(i, patch, stage_time);
                if w.as_ref().is_none_or(|w| w.y0.dim() != patch.valid_view().dim()) {
                    *w = Some(DiffusionWork::new(&patch.valid, ncomp, pg.dim, slots));
                }
                let w = w.as_mut().expect("allocated above");
                physics.diffusion_rhs(patch, &pg, stage_time, &mut w.rhs, &mut w.fluxes);
                if j == 0 {
                    w.y0.assign(&patch.valid_view());
                    w.y_before.assign(&w.y0);
                    w.m0.assign(&w.rhs);
                    for ((f0, f), (a, b)) in
                        w.f0.axes
                            .iter_mut()
                            .zip(&w.fluxes.axes)
                            .zip(w.accumulated.axes.iter_mut().zip(w.accumulated_before.axes.iter_mut()))
                    {
                        f0.assign(f);
                        a.fill(0.0);
                        b.fill(0.0);
                    }
                }
                advance_stage(w, patch.valid_view_mut(), stage, dt);
            });
        drop(local);
        timers.physics += start.elapsed();
    }
    // The step's fluxes into the registers; the new state checked.
    let start = std::time::Instant::now();
    let step_sums = &mut work.items;
    let checked: Vec<(usize, Result<(), BadCell>)> = level
        .patches
        .par_iter()
        .zip(work.diffusion.par_iter())
        .zip(step_sums.par_iter_mut())
        .zip(parts.par_iter_mut())
        .enumerate()
        .filter(|(i, _)| level.is_local(*i))
        .map(|(i, (((patch, w), sums), part))| {
            let w = w.as_ref().expect("every local patch took the stages");
            let sum = &mut sums
                .as_mut()
                .expect("the RK stages allocated the patch's work")
                .step_fluxes;
            for (s, f) in sum.axes.iter_mut().zip(&w.accumulated.axes) {
                *s += f;
            }
            if let Some(part) = part {
                part.add(&w.accumulated, &patch.valid);
            }
            (i, physics.check_state(patch))
        })
        .collect();
    timers.reflux += start.elapsed();
    match first_failure(level, level_index, checked) {
        Some(failure) => Err(failure),
        None => Ok(stage_list.len()),
    }
}

/// Stage `stage` of the patch whose valid cells are `y` (`Y_{j-1}` in, `Y_j` out), from
/// its derivative and fluxes in `w`; `Y_{j-2}` and the accumulated fluxes move on.
fn advance_stage(w: &mut DiffusionWork, y: ndarray::ArrayViewMut4<f64>, stage: &Stage, dt: f64) {
    let Stage {
        mu,
        nu,
        mu_tilde,
        gamma_tilde,
        ..
    } = *stage;
    let (a, b) = (mu_tilde * dt, gamma_tilde * dt);
    let rest = 1.0 - mu - nu;
    Zip::from(y)
        .and(&mut w.y_before)
        .and(&w.y0)
        .and(&w.rhs)
        .and(&w.m0)
        .for_each(|y, before, &y0, &m, &m0| {
            let next = mu * *y + nu * *before + rest * y0 + a * m + b * m0;
            *before = *y;
            *y = next;
        });
    // F_0 = 0, so the (1 - mu - nu) term has nothing to add.
    for (((acc, before), f), f0) in w
        .accumulated
        .axes
        .iter_mut()
        .zip(w.accumulated_before.axes.iter_mut())
        .zip(&w.fluxes.axes)
        .zip(&w.f0.axes)
    {
        Zip::from(acc)
            .and(before)
            .and(f)
            .and(f0)
            .for_each(|acc, before, &f, &f0| {
                let next = mu * *acc + nu * *before + a * f + b * f0;
                *before = *acc;
                *acc = next;
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stages applied to `dy/dt = lambda y + source` from `y0` over `tau`, and the
    /// value after each stage.
    fn run(s: usize, lambda: f64, source: f64, y0: f64, tau: f64) -> Vec<f64> {
        let m = |y: f64| lambda * y + source;
        let (mut before, mut y, m0) = (y0, y0, m(y0));
        let mut out = Vec::new();
        for st in stages(s) {
            let next = st.mu * y
                + st.nu * before
                + (1.0 - st.mu - st.nu) * y0
                + st.mu_tilde * tau * m(y)
                + st.gamma_tilde * tau * m0;
            (before, y) = (y, next);
            out.push(y);
        }
        out
    }

    /// The step's stage count is the smallest stable one: `(s^2 + s - 2) / 4` reaches
    /// `dt / dt_e`, which `s - 1` stages do not (at least 2 stages).
    #[test]
    fn stage_counts_are_the_smallest_stable_ones() {
        for ratio in [0.1, 1.0, 1.0 + 1e-12, 2.5, 10.0, 100.0, 1234.5] {
            let s = stages_for(ratio, 1.0);
            let reach = |s: usize| (s * s + s - 2) as f64 / 4.0;
            assert!(reach(s) >= ratio, "{ratio}: {s}");
            assert!(s == 2 || reach(s - 1) < ratio, "{ratio}: {s}");
        }
        assert_eq!(stages_for(1.0, 1.0), 2);
        assert_eq!(stages_for(10.0, 1.0), 6);
    }

    /// Stability: for every `z = lambda tau` on the stable interval `[-(s^2 + s - 2) / 2,
    /// 0]` (the step's bound, with the forward-Euler limit `2 / |lambda|`), every stage
    /// stays within `[-1, 1]` of a unit start, for s = 2 to 40; just outside the interval
    /// the damping is lost (|R| > 1 somewhere past it for s >= 3).
    #[test]
    fn the_stages_are_stable_on_the_whole_interval() {
        for s in 2..=40 {
            let edge = (s * s + s - 2) as f64 / 2.0;
            for k in 0..=2000 {
                let z = -edge * k as f64 / 2000.0;
                for (j, y) in run(s, z, 0.0, 1.0, 1.0).into_iter().enumerate() {
                    assert!(y.abs() <= 1.0 + 1e-12, "s {s}, z {z}, stage {}: {y}", j + 1);
                }
            }
        }
        let outside = (1..=200).any(|k| {
            let z = -(12.0 * (1.0 + 0.1 * k as f64 / 200.0));
            run(4, z, 0.0, 1.0, 1.0).last().unwrap().abs() > 1.0
        });
        assert!(outside, "s = 4 is unstable somewhat beyond z = -9");
    }

    /// Second order: the step's amplification factor R(z) differs from exp(z) by
    /// O(z^3) (the error over z^3 is bounded as z shrinks, and shrinks 8 times per
    /// halving of z); and stage j of a constant source lands on `c_j tau`, the times the
    /// fills use (exactly, to round-off).
    #[test]
    fn the_stages_are_second_order_and_their_times_are_right() {
        for s in [2, 3, 7, 16] {
            let error = |z: f64| (run(s, z, 0.0, 1.0, 1.0).last().unwrap() - z.exp()).abs();
            let (e1, e2) = (error(-0.02), error(-0.01));
            assert!((e1 / e2 - 8.0).abs() < 0.5, "s {s}: {e1:e} / {e2:e} = {}", e1 / e2);
            let times: Vec<f64> = stages(s).iter().map(|st| st.input_time).skip(1).chain([1.0]).collect();
            for (y, c) in run(s, 0.0, 1.0, 0.0, 1.0).into_iter().zip(times) {
                assert!((y - c).abs() < 1e-14, "s {s}: stage at {y} against {c}");
            }
        }
    }
}
