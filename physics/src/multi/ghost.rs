//! The ghost-fluid pass: each material's state beyond its interface, from the
//! Riemann problem across it (the Riemann ghost-fluid method, SI 3 of the paper).
//!
//! For material m, the cells just outside it (m's level set positive, a face neighbour
//! inside m) take m's star state: the Riemann problem along the level set's normal
//! between m's state (the average of its neighbours inside m, weighted by how far each
//! lies against the normal) and the state of the material present in the cell, or the
//! void's pressure where none is. Its density is the one m's own wave leaves, its
//! normal velocity the interface's, its tangential velocity m's: the interface
//! condition each material's own solver then sees through its stencil. Where the star
//! pressure would be below the void's (tension), the materials separate: the cell is
//! treated as void for m. Cells further out get the star states carried outward along
//! the normal (Jacobi steps of n . grad q = 0, upwind in the level set).
//!
//! Twice: before every RK stage on the cells the material's stencil reads
//! ([`fill_stage`], into the copy its solver gets: the interface condition follows the
//! states within the step, as the ghost-fluid method needs where they change fast),
//! and after every step as a level pass ([`populate`]), storing the extension as far
//! out as the ghost width reaches, from which the next step's far ghost cells start.
//! Every value depends on cells at most the ghost width away (one for the star state,
//! one per extension step): a patch computes exactly what the same work over the whole
//! level would, on any patch layout.

use super::cells::{grown, Cells};
use super::levelset::normal;
use super::phase::{tangential, tangential_traction, PhaseState};
use super::riemann::{against_pressure, solve};
use super::{MultiMaterial, ACTIVE_CELLS, MAX_COMPONENTS};
use crate::materials::strength::SymTensor;
use amr::geometry::IndexBox;
use amr::patch::Patch;
use amr::physics::{PatchGeometry, PhysicsModule};

/// Sets every material's ghost values on the valid cells of `state` (whose ghost
/// cells hold the level's values): the pass after each step, reaching as far from the
/// interface as the ghost width allows, so that the stored ghost values the next step
/// starts from are the extension of the new interface states.
pub fn populate(module: &MultiMaterial, state: &mut Patch, geom: &PatchGeometry) {
    let cells = Cells::of(state.grown());
    let material = module.materials_present(state, &cells);
    let reach = module.ghost_width() - 1;
    for m in 0..module.phases.len() {
        if !module.active(state, &cells, m, geom) {
            continue;
        }
        let (values, _) = fill_material(module, state, &cells, &material, m, geom, reach, reach);
        store(
            module,
            m,
            &values,
            &cells,
            state.valid,
            state.data.as_slice_mut().expect("contiguous"),
            module.offsets[m],
        );
    }
}

/// Material m's ghost values for one RK stage, written into `own` (m's components of
/// `state` as a patch of their own) on every cell its solver's stencil reads from the
/// valid cells: the star states of the stage's own states, so that the interface
/// condition follows the states within the step.
///
/// Returns, over the grown box, the cells beside m whose star state is one of contact
/// with the material there (not a release to void: those materials separate).
pub fn fill_stage(
    module: &MultiMaterial,
    state: &Patch,
    material: &[i32],
    m: usize,
    geom: &PatchGeometry,
    own: &mut Patch,
) -> Vec<bool> {
    let cells = Cells::of(state.grown());
    let reach = module.ghost_width() - 1;
    let stencil = own_stencil(module, m);
    let (values, touching) = fill_material(module, state, &cells, material, m, geom, reach, reach - stencil);
    let region = grown(state.valid, module.dim, stencil);
    let data = own.data.as_slice_mut().expect("contiguous");
    store(module, m, &values, &cells, region, data, 0);
    quieten(module, m, &values, material, &cells, region, data);
    touching
}

/// Replaces material m's old values on the cells of `region` outside m that the stage's
/// ghost values did not reach (beside a corner or a thin feature, where the normal
/// gives no upwind neighbour) with its quiet state where they are not a state it can
/// hold: the solver's stencil reads them, and values its own steps have left there,
/// far from any interface condition, can be anything.
fn quieten(
    module: &MultiMaterial,
    m: usize,
    values: &[Option<PhaseState>],
    material: &[i32],
    cells: &Cells,
    region: IndexBox,
    data: &mut [f64],
) {
    let phase = &*module.phases[m];
    let n = phase.solver().components().len();
    let mut u = vec![0.0; n];
    for (_, o) in cells.each(region) {
        if values[o].is_some() || material[o] == m as i32 {
            continue;
        }
        for (c, v) in u.iter_mut().enumerate() {
            *v = data[c * cells.len + o];
        }
        if u.iter().all(|v| v.is_finite()) && phase.admissible(&phase.state(&u)) {
            continue;
        }
        phase.conserved(&phase.quiet(), &mut u);
        for (c, v) in u.iter().enumerate() {
            data[c * cells.len + o] = *v;
        }
    }
}

/// How far material m's solver reads beyond the valid cells.
fn own_stencil(module: &MultiMaterial, m: usize) -> i64 {
    module.phases[m].solver().ghost_width()
}

/// Writes the conserved form of `values` (where set) on `region` into the components
/// of material m starting at `first` of the storage `data` over `cells`.
fn store(
    module: &MultiMaterial,
    m: usize,
    values: &[Option<PhaseState>],
    cells: &Cells,
    region: IndexBox,
    data: &mut [f64],
    first: usize,
) {
    let phase = &*module.phases[m];
    let mut u = vec![0.0; phase.solver().components().len()];
    for (_, o) in cells.each(region) {
        if let Some(w) = values[o] {
            phase.conserved(&w, &mut u);
            for (c, v) in u.iter().enumerate() {
                data[(first + c) * cells.len + o] = *v;
            }
        }
    }
}

/// Material m's ghost states over the grown box (`None` where the pass sets none: inside
/// m, and where neither a star state nor the extension reaches), and the cells whose
/// star state is one of contact with the material present there.
///
/// Star states on the cells `reach` or fewer from the valid box, then `steps`
/// extension steps, each computing one cell less far out: the values are exact (those
/// of the same steps over the whole level) up to `reach - steps` cells out.
#[allow(clippy::too_many_arguments)]
fn fill_material(
    module: &MultiMaterial,
    state: &Patch,
    cells: &Cells,
    material: &[i32],
    m: usize,
    geom: &PatchGeometry,
    reach: i64,
    steps: i64,
) -> (Vec<Option<PhaseState>>, Vec<bool>) {
    let dim = module.dim;
    let phase = &*module.phases[m];
    let data = state.data.as_slice().expect("patch data is contiguous");
    let phi = &data[module.levelset(m) * cells.len..(module.levelset(m) + 1) * cells.len];
    let state_of = |k: usize, o: usize| {
        let n = module.phases[k].solver().components().len();
        let mut u = [0.0; MAX_COMPONENTS];
        module.read_material(data, cells.len, k, o, &mut u[..n]);
        module.phases[k].state(&u[..n])
    };
    // The extension runs where m's ghost values can matter before the next pass
    // reaches further: within the band a material is active in.
    let band = ACTIVE_CELLS * geom.dx[..dim].iter().copied().fold(f64::INFINITY, f64::min);
    let mine = m as i32;
    let mut ghost: Vec<Option<PhaseState>> = vec![None; cells.len];
    let mut fixed = vec![false; cells.len];
    let mut touching = vec![false; cells.len];

    // Star states on the cells beside m.
    for (_, o) in cells.each(grown(state.valid, dim, reach)) {
        if material[o] == mine
            || !(0..dim).any(|d| material[o - cells.stride[d]] == mine || material[o + cells.stride[d]] == mine)
        {
            continue;
        }
        let n = normal(phi, cells, o, dim, geom.dx);
        let inside: Vec<(f64, usize)> = (0..dim)
            .flat_map(|d| [(d, -1.0), (d, 1.0)])
            .filter_map(|(d, sign)| {
                let y = if sign > 0.0 {
                    o + cells.stride[d]
                } else {
                    o - cells.stride[d]
                };
                (material[y] == mine).then_some(((-sign * n[d]).max(0.0), y))
            })
            .collect();
        let weighted = inside.iter().any(|(w, _)| *w > 0.0);
        let w_m = PhaseState::mean(
            inside
                .iter()
                .map(|&(w, y)| (if weighted { w } else { 1.0 }, state_of(m, y))),
        )
        .expect("at least one neighbour inside m");
        let other = (material[o] >= 0).then(|| (material[o] as usize, state_of(material[o] as usize, o)));
        if let Some((star, contact)) = star_state(module, m, &w_m, other, n) {
            ghost[o] = Some(star);
            fixed[o] = true;
            touching[o] = contact;
        }
    }

    // The extension outward, one cell per step.
    for step in 0..steps {
        let region = grown(state.valid, dim, reach - 1 - step);
        let previous = ghost.clone();
        for (_, o) in cells.each(region) {
            if material[o] == mine || fixed[o] || phi[o] > band {
                continue;
            }
            let upwind = (0..dim)
                .flat_map(|d| [o - cells.stride[d], o + cells.stride[d]])
                .filter_map(|y| {
                    let closer = phi[o] - phi[y];
                    (closer > 0.0 && material[y] != mine).then(|| {
                        let value = previous[y].unwrap_or_else(|| state_of(m, y));
                        (closer, value)
                    })
                });
            if let Some(w) = PhaseState::mean(upwind).filter(|w| phase.admissible(w)) {
                ghost[o] = Some(w);
            }
        }
    }
    (ghost, touching)
}

/// Material m's star state at an interface of unit normal `n` (out of m), from its
/// state `w_m` beside the interface and the state `other` of the material across it
/// (`None`: void), if it is one m can hold, and whether it is one of contact (not a
/// release to the void's pressure).
///
/// Normal: the interface Riemann problem in the normal stress (written as a pressure,
/// `P = p - S_nn`) and the normal velocity; its star values replace m's, the density
/// is the one m's wave leaves, `S_nn` is kept. Below the void's pressure the
/// materials separate, and m's star state is the release to it.
///
/// Tangential, for a solid (shear impedance `Z = rho c_s` > 0): the linear shear-wave
/// problem, whose invariants `tau - Z v` (from m) and `tau + Z v` (from across) meet
/// at the star tangential velocity and traction
///
/// ```text
///     v* = (tau_o - tau_m + Z_m v_m + Z_o v_o) / (Z_m + Z_o),   tau* = tau_m + Z_m (v* - v_m),
/// ```
///
/// with `tau` the tangential part of `S . n`: materials in contact stick; a fluid or
/// void across (`Z_o = 0`, `tau_o = 0`) leaves the solid's surface free of shear
/// traction. The deviatoric stress takes the traction change as `dtau n + n dtau`
/// (traceless, `n . S . n` unchanged). A fluid's tangential velocity is its own.
fn star_state(
    module: &MultiMaterial,
    m: usize,
    w_m: &PhaseState,
    other: Option<(usize, PhaseState)>,
    n: [f64; 3],
) -> Option<(PhaseState, bool)> {
    let phase = &*module.phases[m];
    let dot = |a: [f64; 3]| -> f64 { (0..3).map(|d| a[d] * n[d]).sum() };
    let un_m = dot(w_m.velocity);
    let side_m = phase.side(w_m, n);
    let contact = other.and_then(|(k, w_o)| {
        let side_o = module.phases[k].side(&w_o, n);
        solve(&side_m, un_m, &side_o, dot(w_o.velocity), module.void_pressure).map(|star| (star, k, w_o))
    });
    let (big_p, un, rho) = match &contact {
        Some((star, _, _)) => (star.p, star.u, star.rho_left),
        None => {
            let (un, rho) = against_pressure(&side_m, un_m, module.void_pressure);
            (module.void_pressure, un, rho)
        }
    };
    let mut velocity = w_m.velocity;
    for d in 0..3 {
        velocity[d] += (un - un_m) * n[d];
    }
    let mut stress = w_m.stress;
    let z_m = phase.shear_impedance(w_m);
    if z_m > 0.0 {
        let (tau_m, v_m) = (tangential_traction(&w_m.stress, n), tangential(w_m.velocity, n));
        let (tau_o, v_o, z_o) = match &contact {
            Some((_, k, w_o)) => (
                tangential_traction(&w_o.stress, n),
                tangential(w_o.velocity, n),
                module.phases[*k].shear_impedance(w_o),
            ),
            None => ([0.0; 3], [0.0; 3], 0.0),
        };
        let mut dtau = [0.0; 3];
        for d in 0..3 {
            let v_star = (tau_o[d] - tau_m[d] + z_m * v_m[d] + z_o * v_o[d]) / (z_m + z_o);
            velocity[d] += v_star - v_m[d];
            dtau[d] = z_m * (v_star - v_m[d]);
        }
        let mut change = [[0.0; 3]; 3];
        for (i, row) in change.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = dtau[i] * n[j] + n[i] * dtau[j];
            }
        }
        stress = stress + SymTensor::from_matrix(&change);
    }
    let star = PhaseState {
        rho,
        velocity,
        p: big_p + super::phase::normal_stress(&stress, n),
        stress,
        extra: w_m.extra,
    };
    phase.admissible(&star).then_some((star, contact.is_some()))
}
