//! What the module reports: the stable time step, the state check, plot fields and
//! refinement criteria.

use super::layout::stress_pairs;
use super::reaction::Chemistry;
use super::state::{for_each_cell, tensor_entry, CellState};
use super::{Solid, AXIS_NAMES};
use amr::patch::Patch;
use amr::physics::{BadCell, PatchGeometry};
use amr::IntVect;
use ndarray::Array4;

/// Refinement criteria the module supplies (see [`tag`]).
pub const CRITERIA: [&str; 3] = ["shock", "von_mises", "plastic_strain_rate"];

/// The stable step at CFL 1: `1 / max sum_d (|u_d| + c_L) / dx_d`.
pub fn max_dt(solid: &Solid, state: &Patch, geom: &PatchGeometry) -> f64 {
    let mut max_rate: f64 = 0.0;
    let inv_dx = geom.dx.map(|h| 1.0 / h);
    let dim = solid.dim();
    for_each_cell(state, solid.layout.ncomp, &state.valid, |_, u| {
        let c = CellState::new(&solid.layout, u);
        let p = solid.pressure(c.rho, c.e);
        let cl = solid.longitudinal_sound_speed_sq(c.rho, c.e, p).0.max(0.0).sqrt();
        let rate: f64 = (0..dim).map(|d| (c.velocity[d].abs() + cl) * inv_dx[d]).sum();
        max_rate = max_rate.max(rate);
    });
    1.0 / max_rate
}

/// The first valid cell with a non-finite component, no positive density, or no
/// positive squared longitudinal sound speed (tension beyond what the EOS sustains).
pub fn check_state(solid: &Solid, state: &Patch) -> Result<(), BadCell> {
    let mut first: Option<BadCell> = None;
    let ncomp = solid.layout.ncomp;
    for_each_cell(state, ncomp, &state.valid, |p, u| {
        if first.is_some() {
            return;
        }
        first = if let Some(c) = (0..ncomp).find(|&c| !u[c].is_finite()) {
            Some(BadCell::new(p, &solid.components[c].name, u[c], "not a finite number"))
        } else if u[0] <= 0.0 {
            Some(BadCell::new(p, "density", u[0], "not positive"))
        } else {
            let c = CellState::new(&solid.layout, u);
            let pressure = solid.pressure(c.rho, c.e);
            let (cl2, _) = solid.longitudinal_sound_speed_sq(c.rho, c.e, pressure);
            if cl2 > 0.0 {
                None
            } else {
                Some(BadCell::new(
                    p,
                    "pressure",
                    pressure,
                    "beyond the material's tension limit (no sound speed)",
                ))
            }
        };
    });
    first.map_or(Ok(()), Err)
}

/// Components, then `x_velocity`.., `pressure`, `longitudinal_sound_speed`, the
/// stored `dev_stress_ij`, the Cauchy normal stresses `stress_ii = -p + S_ii` of the
/// problem's axes, `von_mises`, `plastic_strain` and `temperature`
/// (`plastic_strain_rate` and the M-JC localization latch `localized`, 0 or 1, are
/// components); a reacting solid adds the mass fractions `Y_hmx`, `Y_fragments`,
/// `Y_intermediate`, `Y_final` and `reaction_rate`, the heat release per volume
/// `rho Qdot(Y, T)` (W/m^3) of the cell's state.
pub fn plot_fields(solid: &Solid) -> Vec<String> {
    let dim = solid.dim();
    let mut names: Vec<String> = solid.components.iter().map(|c| c.name.clone()).collect();
    for axis in AXIS_NAMES.iter().take(dim) {
        names.push(format!("{axis}_velocity"));
    }
    names.push("pressure".into());
    names.push("longitudinal_sound_speed".into());
    for &(i, j) in stress_pairs(dim) {
        names.push(format!("dev_stress_{}{}", AXIS_NAMES[i], AXIS_NAMES[j]));
    }
    for axis in AXIS_NAMES.iter().take(dim) {
        names.push(format!("stress_{axis}{axis}"));
    }
    for name in ["von_mises", "plastic_strain", "temperature"] {
        names.push(name.into());
    }
    if solid.chemistry().is_some() {
        names.extend(super::reaction::mass_fraction_fields());
        names.push("reaction_rate".into());
    }
    names
}

/// The plot fields of [`plot_fields`] on `region`.
pub fn derive_plot_fields(solid: &Solid, state: &Patch, region: &amr::IndexBox, out: &mut Array4<f64>) {
    let lo = region.lo;
    let dim = solid.dim();
    let ncomp = solid.layout.ncomp;
    let pairs = stress_pairs(dim);
    for_each_cell(state, ncomp, region, |p, u| {
        let (i, j, k) = (
            (p[0] - lo[0]) as usize,
            (p[1] - lo[1]) as usize,
            (p[2] - lo[2]) as usize,
        );
        let c = CellState::new(&solid.layout, u);
        let pressure = solid.pressure(c.rho, c.e);
        let (cl2, _) = solid.longitudinal_sound_speed_sq(c.rho, c.e, pressure);
        let mut values = u[..ncomp].to_vec();
        values.extend_from_slice(&c.velocity[..dim]);
        values.push(pressure);
        values.push(cl2.max(0.0).sqrt());
        values.extend(pairs.iter().map(|&(a, b)| tensor_entry(&c.stress, a, b)));
        values.extend((0..dim).map(|a| -pressure + tensor_entry(&c.stress, a, a)));
        values.push(c.stress.von_mises());
        values.push(c.plastic_strain);
        let temperature = solid.temperature(&c);
        values.push(temperature);
        if let Some(chemistry) = solid.chemistry() {
            let y = Chemistry::mass_fractions(solid, u);
            values.extend_from_slice(&y);
            values.push(chemistry.heat_release_per_volume(c.rho, &y, temperature));
        }
        for (n, v) in values.into_iter().enumerate() {
            out[[n, k, j, i]] = v;
        }
    });
}

/// Criteria on the valid cells of `state` (ghost cells filled):
///
/// - `shock`: a pressure jump between a cell's neighbours on some axis larger than
///   `threshold` times the cell's longitudinal modulus `rho c_L^2` (so `threshold` is
///   about the jump of volumetric strain that counts; an elastic precursor at the
///   Hugoniot elastic limit of a metal is ~1e-3), in compression (negative velocity
///   divergence). Relative pressure jumps would not do: a solid's ambient pressure is
///   near zero.
/// - `von_mises`: von Mises stress above `threshold` Pa.
/// - `plastic_strain_rate`: equivalent plastic strain rate above `threshold` 1/s
///   (shear bands).
pub fn tag(solid: &Solid, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
    let layout = solid.layout;
    match name {
        "shock" => Some(shock(solid, threshold, state, geom)),
        "von_mises" | "plastic_strain_rate" => {
            let mut flags = Vec::with_capacity(state.valid.num_cells() as usize);
            for_each_cell(state, layout.ncomp, &state.valid, |_, u| {
                let value = if name == "von_mises" {
                    CellState::new(&layout, u).stress.von_mises()
                } else {
                    u[layout.strain_rate]
                };
                flags.push(value > threshold);
            });
            Some(flags)
        }
        _ => None,
    }
}

fn shock(solid: &Solid, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Vec<bool> {
    let dim = solid.dim();
    let mut one = [0; 3];
    one[..dim].fill(1);
    let region = state.valid.grow(one);
    // (pressure, longitudinal modulus, velocity) of every cell of the grown box.
    let mut cells = Vec::with_capacity(region.num_cells() as usize);
    for_each_cell(state, solid.layout.ncomp, &region, |_, u| {
        let c = CellState::new(&solid.layout, u);
        let p = solid.pressure(c.rho, c.e);
        let (cl2, _) = solid.longitudinal_sound_speed_sq(c.rho, c.e, p);
        cells.push((p, c.rho * cl2, c.velocity));
    });
    let at = |p: IntVect| &cells[region.offset(p)];
    state
        .valid
        .cells()
        .map(|p| {
            let modulus = at(p).1;
            let mut jump: f64 = 0.0;
            let mut divergence = 0.0;
            for d in 0..dim {
                let (mut lo, mut hi) = (p, p);
                lo[d] -= 1;
                hi[d] += 1;
                let ((pl, _, ul), (ph, _, uh)) = (at(lo), at(hi));
                jump = jump.max((ph - pl).abs() / modulus);
                divergence += (uh[d] - ul[d]) / (2.0 * geom.dx[d]);
            }
            jump > threshold && divergence < 0.0
        })
        .collect()
}
