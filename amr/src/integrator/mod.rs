//! Strong-stability-preserving Runge-Kutta (SSP-RK3, Shu & Osher 1988) on one level.
//!
//! The stages are u1 = u0 + dt L(u0), u2 = 3/4 u0 + 1/4 (u1 + dt L(u1)),
//! u = 1/3 u0 + 2/3 (u2 + dt L(u2)), with ghost cells filled before each stage at the
//! stage's time (t, t + dt, t + dt/2). After each stage's update the physics module's
//! pointwise correction (`PhysicsModule::correct_state`, e.g. a plastic return) runs on
//! the patch. A module's diffusion operator then takes the same step with RKL2
//! super-time-stepping ([`super_step`]).

pub mod super_step;

use crate::flux_register::{FinePart, FluxRegister};
use crate::geometry::IndexBox;
use crate::level::Level;
use crate::patch::Patch;
use crate::physics::{BadCell, FaceFluxes, PatchGeometry, PhysicsModule};
use crate::timers::{Phase, PhaseTimers};
use ndarray::{Array4, Zip};
use rayon::prelude::*;
use std::fmt;
use std::time::Duration;

/// A step that produced an unphysical state: where, and what.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFailure {
    pub level: usize,
    /// The first failing patch (global index) over all ranks.
    pub patch: usize,
    /// The bad cell, on the rank that owns the patch (`None` on the others).
    pub bad: Option<BadCell>,
}

impl fmt::Display for StepFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.bad {
            Some(bad) => write!(f, "level {}, patch {}, {}", self.level, self.patch, bad),
            None => write!(
                f,
                "level {}, patch {} (on another rank, which reports the cell)",
                self.level, self.patch
            ),
        }
    }
}

impl std::error::Error for StepFailure {}

/// The geometry a physics module sees for patches of `level`.
pub fn patch_geometry(level: &Level) -> PatchGeometry {
    PatchGeometry {
        dim: level.geom.dim,
        dx: level.geom.dx(),
        prob_lo: level.geom.prob_lo,
    }
}

/// The stable time step of the level at CFL number one (the minimum over patches).
pub fn max_dt(level: &Level, physics: &dyn PhysicsModule) -> f64 {
    level_minimum(level, |p, pg| physics.max_dt(p, pg))
}

/// The minimum of `f` over the patches of `level` on every rank (collective).
fn level_minimum(level: &Level, f: impl Fn(&Patch, &PatchGeometry) -> f64 + Sync) -> f64 {
    let pg = patch_geometry(level);
    let local = level
        .patches
        .par_iter()
        .enumerate()
        .filter(|(i, _)| level.is_local(*i))
        .map(|(_, p)| f(p, &pg))
        .reduce(|| f64::INFINITY, f64::min);
    level.comm.min(local)
}

/// Fills the ghost cells of the patches of the level being advanced, for data at a given
/// time, that the same-level exchange does not: coarse-fine interpolation in space and
/// time, then physical boundaries. The caller knows the hierarchy, the integrator does
/// not; before each stage's parallel pass the integrator scatters the exchange and calls
/// `prepare` (on every rank together: what the fills need from other ranks), then in
/// the pass `fill` on each patch, right before the patch's right-hand side.
pub trait StageFill: Sync {
    /// Collective: gathers what the fills for data at `time` need from other ranks.
    fn prepare(&mut self, time: f64) {
        let _ = time;
    }

    /// Fills the ghost cells of patch `i` that the exchange left, for data at `time`.
    fn fill(&self, i: usize, patch: &mut Patch, time: f64);
}

/// A closure is a fill that needs nothing from other ranks (physical boundaries only).
impl<F: Fn(usize, &mut Patch, f64) + Sync> StageFill for F {
    fn fill(&self, i: usize, patch: &mut Patch, time: f64) {
        self(i, patch, time)
    }
}

/// The SSP-RK3 weights of the three stages' fluxes in the step: u^{n+1} = u^n +
/// dt (L0 + L1 + 4 L2) / 6. The flux register accumulates fluxes with them.
pub const STAGE_WEIGHTS: [f64; 3] = [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0];

/// Work arrays of one level's step, kept by the caller from step to step so that they
/// are allocated only when the patch layout changes.
#[derive(Default)]
pub struct StepWork {
    items: Vec<Option<PatchWork>>,
    diffusion: Vec<Option<super_step::DiffusionWork>>,
    diffusion_stages: usize,
}

/// One patch's work arrays.
struct PatchWork {
    valid: IndexBox,
    /// The stage's right-hand side and fluxes.
    rhs: Array4<f64>,
    fluxes: FaceFluxes,
    /// The fluxes integrated over the step: dt * sum of stage weight * stage flux, plus
    /// the diffusion's.
    step_fluxes: FaceFluxes,
}

impl StepWork {
    /// The step-integrated face fluxes of every patch (dt * sum of stage weight * stage
    /// flux) of the last step, for the flux registers (`None` for other ranks' patches).
    pub fn flux_sums(&self) -> Vec<Option<&FaceFluxes>> {
        self.items.iter().map(|w| w.as_ref().map(|w| &w.step_fluxes)).collect()
    }

    /// The RKL2 stages the last step's diffusion took (0 without diffusion).
    pub fn diffusion_stages(&self) -> usize {
        self.diffusion_stages
    }
}

/// Advances `level` from `time` by `dt` with SSP-RK3 and checks the new state. On an
/// unphysical state the level is restored to its state before the step.
///
/// Each stage fills the ghost cells first (for the stage's time, the first stage for
/// `time`): the exchange's gather, then one parallel pass in which every patch gets its
/// exchange values, `fill` (coarse-fine and boundaries) and its update, and publishes
/// its updated values for the next stage's exchange, so that only the first stage needs
/// a gather of its own. Fusing the fill into the update's pass halves the
/// synchronisations per stage and lets the uneven cost of filling different patches
/// balance against the physics. The first stage also copies each filled patch into
/// `step_start`, the step's u0, which the caller keeps (a coarse level interpolates from it
/// in time). `work` keeps the work arrays between steps and, after the step, each
/// patch's face fluxes integrated over the step for refluxing; when `register` is
/// given (the flux register between the coarser level and this one), the last stage's
/// pass adds each patch's fluxes to it. The wall time of a fused pass is charged to
/// physics, ghost exchange and reflux in the proportion of the time the patches spent
/// in each. A module's diffusion then takes the same step ([`super_step`]), its
/// fluxes added to the step's and to the register.
#[allow(clippy::too_many_arguments)]
pub fn advance_level(
    level: &mut Level,
    level_index: usize,
    physics: &dyn PhysicsModule,
    fill: &mut dyn StageFill,
    time: f64,
    dt: f64,
    step_start: &mut Vec<Patch>,
    timers: &mut PhaseTimers,
    work: &mut StepWork,
    register: Option<&mut FluxRegister>,
) -> Result<(), StepFailure> {
    let comps = physics.components();
    let pg = patch_geometry(level);
    let ncomp = comps.len();
    // (weight of u0, weight of the stage result, time of the stage's input data)
    let stages = [
        (0.0, 1.0, time),
        (0.75, 0.25, time + dt),
        (1.0 / 3.0, 2.0 / 3.0, time + 0.5 * dt),
    ];
    work.items.resize_with(level.patches.len(), || None);
    let same_layout = step_start.len() == level.patches.len()
        && step_start
            .iter()
            .zip(&level.patches)
            .all(|(a, b)| a.valid == b.valid && a.data.dim() == b.data.dim());
    if !same_layout {
        *step_start = level.patches.clone();
    }
    let mut parts: Vec<Option<FinePart>> =
        register.map_or_else(Vec::new, |r| r.fine_parts().into_iter().map(Some).collect());
    parts.resize_with(level.patches.len(), || None);
    let mut checked: Vec<(usize, Result<(), BadCell>)> = Vec::new();
    for (stage, (w_old, w_new, stage_time)) in stages.into_iter().enumerate() {
        timers.time(Phase::GhostExchange, || {
            // Later stages scatter what the previous pass published.
            if stage == 0 {
                level.gather_exchange();
            }
            fill.prepare(stage_time);
        });
        let fill = &*fill;
        let flux_weight = dt * STAGE_WEIGHTS[stage];
        let last = stage == 2;
        let region = std::time::Instant::now();
        let (patches, exchange, outboxes, local) = level.patches_and_exchange();
        // (patch, its check, time spent filling, computing, adding to the register)
        let results: Vec<(usize, Result<(), BadCell>, [Duration; 3])> = patches
            .par_iter_mut()
            .zip(step_start.par_iter_mut())
            .zip(work.items.par_iter_mut())
            .zip(outboxes.par_iter_mut())
            .zip(parts.par_iter_mut())
            .enumerate()
            .filter(|(i, _)| local(*i))
            .map(|(i, ((((patch, u0), w), outbox), part))| {
                let filling = std::time::Instant::now();
                exchange.scatter(i, patch);
                fill.fill(i, patch, stage_time);
                let computing = std::time::Instant::now();
                let fill_time = computing - filling;
                if stage == 0 {
                    u0.data.assign(&patch.data);
                }
                if w.as_ref().is_none_or(|w| w.valid != patch.valid) {
                    let s = patch.valid.size();
                    *w = Some(PatchWork {
                        valid: patch.valid,
                        rhs: Array4::zeros((ncomp, s[2] as usize, s[1] as usize, s[0] as usize)),
                        fluxes: FaceFluxes::new(&patch.valid, pg.dim, physics.face_slots()),
                        step_fluxes: FaceFluxes::new(&patch.valid, pg.dim, physics.face_slots()),
                    });
                }
                let PatchWork {
                    rhs,
                    fluxes,
                    step_fluxes: sum,
                    ..
                } = w.as_mut().expect("allocated above");
                physics.rhs(patch, &pg, stage_time, rhs, fluxes);
                for (acc, f) in sum.axes.iter_mut().zip(&fluxes.axes) {
                    if stage == 0 {
                        Zip::from(acc).and(f).for_each(|a, &v| *a = flux_weight * v);
                    } else {
                        Zip::from(acc).and(f).for_each(|a, &v| *a += flux_weight * v);
                    }
                }
                Zip::from(patch.valid_view_mut())
                    .and(u0.valid_view())
                    .and(&*rhs)
                    .for_each(|u, &a, &l| *u = w_old * a + w_new * (*u + dt * l));
                physics.correct_state(patch, &pg, w_new * dt);
                let result = if last {
                    physics
                        .split_step(patch, &pg, time, dt)
                        .and_then(|()| physics.check_state(patch))
                } else {
                    Ok(())
                };
                let computed = computing.elapsed();
                // While the patch is in cache: the next stage's exchange values, or after
                // the last stage the step's fluxes for the register.
                let after = std::time::Instant::now();
                if !last {
                    exchange.publish(i, patch, outbox);
                    return (i, result, [fill_time + after.elapsed(), computed, Duration::ZERO]);
                }
                if let Some(part) = part {
                    part.add(sum, &patch.valid);
                }
                (i, result, [fill_time, computed, after.elapsed()])
            })
            .collect();
        drop(local);
        if !last {
            level.exchange_published();
        }
        let wall = region.elapsed();
        let cpu = results.iter().fold([Duration::ZERO; 3], |acc, r| {
            [acc[0] + r.2[0], acc[1] + r.2[1], acc[2] + r.2[2]]
        });
        let total_cpu: f64 = cpu.iter().map(Duration::as_secs_f64).sum();
        let share = |d: Duration| {
            if total_cpu > 0.0 {
                d.as_secs_f64() / total_cpu
            } else {
                0.0
            }
        };
        let (fill_wall, reflux_wall) = (wall.mul_f64(share(cpu[0])), wall.mul_f64(share(cpu[2])));
        timers.ghost_exchange += fill_wall;
        timers.reflux += reflux_wall;
        timers.physics += wall.saturating_sub(fill_wall + reflux_wall);
        checked = results.into_iter().map(|r| (r.0, r.1)).collect();
    }
    let failure = match first_failure(level, level_index, checked) {
        Some(failure) => Some(failure),
        None => super_step::diffuse_level(level, level_index, physics, fill, time, dt, timers, work, &mut parts)
            .map(|stages| work.diffusion_stages = stages)
            .err(),
    };
    let Some(failure) = failure else {
        return Ok(());
    };
    // Leave the level as it was before the step: the last good state.
    for (p, u0) in level.patches.iter_mut().zip(step_start.iter()) {
        p.data.assign(&u0.data);
    }
    Err(failure)
}

/// The first failing patch of `level` (index `level_index`) over all ranks, from this
/// rank's `checked` results per patch (collective: every rank learns the same patch, so
/// that all stop together; the cell is known on its owner's rank).
pub fn first_failure(
    level: &Level,
    level_index: usize,
    checked: impl IntoIterator<Item = (usize, Result<(), BadCell>)>,
) -> Option<StepFailure> {
    let first_bad = checked.into_iter().find_map(|(i, r)| r.err().map(|bad| (i, bad)));
    let mine = first_bad.as_ref().map_or(u64::MAX, |(i, _)| *i as u64);
    let first = level
        .comm
        .all_gather_u64(&[mine])
        .iter()
        .map(|v| v[0])
        .min()
        .unwrap_or(u64::MAX);
    (first != u64::MAX).then(|| StepFailure {
        level: level_index,
        patch: first as usize,
        bad: first_bad.filter(|(i, _)| *i as u64 == first).map(|(_, bad)| bad),
    })
}
