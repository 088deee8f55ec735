//! Compressible flow: the Euler equations with stiffened-gas materials.
//!
//! Finite volumes with 5th-order WENO-Z on characteristic variables of the primitive
//! system ([`sweep`]), HLLC fluxes ([`hllc`]) and, through the framework, SSP-RK3 in
//! time. Faces use one flux point each (dimension by dimension), which is 5th order in
//! 1-D and 2nd order for genuinely multi-dimensional nonlinear flow (Zhang, Zhang & Shu,
//! J. Comput. Phys. 230, 2011).
//!
//! State components: `density`, the momenta the dimension has, `total_energy` and, when
//! more than one material is present, the advected mixture parameters `eos_alpha`,
//! `eos_beta` (see [`eos`]).

pub mod eos;
pub mod hllc;
pub mod layout;
pub mod sweep;
pub mod weno;

use crate::line_sweep::LineSweep;
use amr::component::ComponentInfo;
use amr::patch::Patch;
use amr::physics::{BadCell, FaceFluxes, PatchGeometry, PhysicsModule};
use eos::{internal_energy, pressure, sound_speed_sq, StiffenedGas};
use layout::{ALPHA, BETA, ENERGY, NSLOT, P, RHO, UN, UT1};
use ndarray::Array4;
use std::cell::Cell;

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

thread_local! {
    /// This thread's line work arrays, kept from call to call: `rhs` runs on every
    /// patch every RK stage, and allocating them each time costs about 2 % of a run.
    static LINE: Cell<Option<sweep::Line>> = const { Cell::new(None) };
}

/// A primitive state: density, velocity, pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    pub rho: f64,
    pub velocity: [f64; 3],
    pub p: f64,
}

/// The compressible-flow module.
#[derive(Clone, Debug)]
pub struct Euler {
    dim: usize,
    /// With one material its parameters are constants; with more they are advected.
    multi_material: bool,
    single: StiffenedGas,
    components: Vec<ComponentInfo>,
}

impl Euler {
    /// A module for `dim` dimensions; `materials` lists every material the problem uses.
    pub fn new(dim: usize, materials: &[StiffenedGas]) -> Self {
        assert!((1..=3).contains(&dim) && !materials.is_empty());
        let multi_material = materials.iter().any(|m| m != &materials[0]);
        let mut components = vec![ComponentInfo::conserved_scalar("density")];
        for (d, axis) in AXIS_NAMES.iter().enumerate().take(dim) {
            components.push(ComponentInfo::conserved_vector_component(
                &format!("{axis}_momentum"),
                d,
            ));
        }
        components.push(ComponentInfo::conserved_scalar("total_energy"));
        if multi_material {
            // The face velocity goes to the face-flux slot after the components.
            let face_velocity = components.len() + 2;
            components.push(ComponentInfo::advected_scalar("eos_alpha", face_velocity));
            components.push(ComponentInfo::advected_scalar("eos_beta", face_velocity));
        }
        Euler {
            dim,
            multi_material,
            single: materials[0],
            components,
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    fn energy_index(&self) -> usize {
        self.dim + 1
    }

    /// The conserved state of material `material` at primitive state `w`.
    pub fn conserved(&self, w: &Primitive, material: &StiffenedGas) -> Vec<f64> {
        let mut u = Vec::with_capacity(self.components.len());
        u.push(w.rho);
        let mut ke = 0.0;
        for d in 0..self.dim {
            u.push(w.rho * w.velocity[d]);
            ke += 0.5 * w.rho * w.velocity[d] * w.velocity[d];
        }
        u.push(internal_energy(w.p, material.alpha(), material.beta()) + ke);
        if self.multi_material {
            u.push(material.alpha());
            u.push(material.beta());
        }
        u
    }

    /// The primitive state of conserved components `u`.
    pub fn primitive(&self, u: &[f64]) -> Primitive {
        let (alpha, beta) = self.mixture(u);
        let rho = u[0];
        let mut velocity = [0.0; 3];
        let mut ke = 0.0;
        for d in 0..self.dim {
            velocity[d] = u[1 + d] / rho;
            ke += 0.5 * u[1 + d] * velocity[d];
        }
        let p = pressure(u[self.energy_index()] - ke, alpha, beta);
        Primitive { rho, velocity, p }
    }

    fn mixture(&self, u: &[f64]) -> (f64, f64) {
        if self.multi_material {
            (u[self.dim + 2], u[self.dim + 3])
        } else {
            (self.single.alpha(), self.single.beta())
        }
    }

    /// Why the state `u` of cell `p` is not physical, if it is not.
    fn check_cell(&self, p: amr::IntVect, u: &[f64; NSLOT]) -> Option<BadCell> {
        for (c, v) in u.iter().enumerate().take(self.components.len()) {
            if !v.is_finite() {
                return Some(BadCell::new(p, &self.components[c].name, *v, "not a finite number"));
            }
        }
        if u[0] <= 0.0 {
            return Some(BadCell::new(p, "density", u[0], "not positive"));
        }
        let w = self.primitive(u);
        let (alpha, beta) = self.mixture(u);
        let c2 = sound_speed_sq(w.rho, w.p, alpha, beta);
        if c2.is_nan() || c2 <= 0.0 {
            return Some(BadCell::new(
                p,
                "pressure",
                w.p,
                "below the material's tension limit (p + p_inf <= 0)",
            ));
        }
        None
    }

    /// Calls `f` with every cell of `region` (inside the grown box) and its components,
    /// x fastest, reading the storage directly (this runs on every cell every step).
    fn for_each_cell(&self, state: &Patch, region: &amr::IndexBox, mut f: impl FnMut(amr::IntVect, &[f64; NSLOT])) {
        let data = state.data.as_slice().expect("patch data is contiguous");
        let g = state.grown();
        let gs = g.size().map(|v| v as usize);
        let comp_stride = gs[0] * gs[1] * gs[2];
        let ncomp = self.components.len();
        let mut u = [0.0; NSLOT];
        for k in region.lo[2]..=region.hi[2] {
            for j in region.lo[1]..=region.hi[1] {
                let row = ((k - g.lo[2]) as usize * gs[1] + (j - g.lo[1]) as usize) * gs[0];
                for i in region.lo[0]..=region.hi[0] {
                    let o = row + (i - g.lo[0]) as usize;
                    for (c, v) in u.iter_mut().enumerate().take(ncomp) {
                        *v = data[c * comp_stride + o];
                    }
                    f([i, j, k], &u);
                }
            }
        }
    }

    fn rhs_impl<const NT: usize, const MULTI: bool>(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        rhs.fill(0.0);
        let dim = self.dim;
        let energy = self.energy_index();
        let data = state.data.as_slice().expect("patch data is contiguous");
        let (alpha0, beta0) = (self.single.alpha(), self.single.beta());
        let rhs = rhs.as_slice_mut().expect("rhs is contiguous");
        let mut line = LINE.take().unwrap_or_default();

        for d in 0..dim {
            let lines = LineSweep::new(state, dim, d, sweep::GHOST);
            // Velocity components in the rotated frame: normal first.
            let perm = lines.perm;
            line.resize(lines.len);
            let fdata = fluxes.axes[d].as_slice_mut().expect("flux array is contiguous");
            let inv_dx = 1.0 / geom.dx[d];

            lines.for_each_line(|start| {
                for m in 0..lines.len + 2 * sweep::GHOST {
                    let o = start.grown + m * lines.step.grown;
                    let rho = data[o];
                    let inv_rho = 1.0 / rho;
                    let cells = &mut line.cells;
                    cells[RHO][m] = rho;
                    let un = data[(1 + perm[0]) * lines.comp.grown + o] * inv_rho;
                    cells[UN][m] = un;
                    let mut v2 = un * un;
                    for t in 0..NT {
                        let ut = data[(1 + perm[1 + t]) * lines.comp.grown + o] * inv_rho;
                        cells[UT1 + t][m] = ut;
                        v2 += ut * ut;
                    }
                    let (alpha, beta) = if MULTI {
                        (
                            data[(dim + 2) * lines.comp.grown + o],
                            data[(dim + 3) * lines.comp.grown + o],
                        )
                    } else {
                        (alpha0, beta0)
                    };
                    cells[ALPHA][m] = alpha;
                    cells[BETA][m] = beta;
                    let p = pressure(data[energy * lines.comp.grown + o] - 0.5 * rho * v2, alpha, beta);
                    cells[P][m] = p;
                    line.c2[m] = sound_speed_sq(rho, p, alpha, beta);
                }
                line.fluxes::<NT, MULTI>();
                let (flux, u_face) = (&line.flux, &line.u_face);

                // Slot of the rotated flux that feeds each stored component.
                for (f, fl) in flux.iter().enumerate() {
                    let o = start.face + f * lines.step.face;
                    fdata[o] = fl[RHO];
                    fdata[(1 + perm[0]) * lines.comp.face + o] = fl[UN];
                    for t in 0..NT {
                        fdata[(1 + perm[1 + t]) * lines.comp.face + o] = fl[UT1 + t];
                    }
                    fdata[energy * lines.comp.face + o] = fl[ENERGY];
                    if MULTI {
                        fdata[(dim + 2) * lines.comp.face + o] = fl[ALPHA];
                        fdata[(dim + 3) * lines.comp.face + o] = fl[BETA];
                        fdata[(dim + 4) * lines.comp.face + o] = u_face[f];
                    }
                }
                for m in 0..lines.len {
                    let o = start.cell + m * lines.step.cell;
                    let (lo, hi) = (&flux[m], &flux[m + 1]);
                    rhs[o] -= (hi[RHO] - lo[RHO]) * inv_dx;
                    rhs[(1 + perm[0]) * lines.comp.cell + o] -= (hi[UN] - lo[UN]) * inv_dx;
                    for t in 0..NT {
                        rhs[(1 + perm[1 + t]) * lines.comp.cell + o] -= (hi[UT1 + t] - lo[UT1 + t]) * inv_dx;
                    }
                    rhs[energy * lines.comp.cell + o] -= (hi[ENERGY] - lo[ENERGY]) * inv_dx;
                    if MULTI {
                        // d(phi)/dt = -d(u phi)/dx + phi du/dx (Johnsen & Colonius 2006).
                        let du = (u_face[m + 1] - u_face[m]) * inv_dx;
                        let cell = m + sweep::GHOST;
                        rhs[(dim + 2) * lines.comp.cell + o] +=
                            -(hi[ALPHA] - lo[ALPHA]) * inv_dx + line.cells[ALPHA][cell] * du;
                        rhs[(dim + 3) * lines.comp.cell + o] +=
                            -(hi[BETA] - lo[BETA]) * inv_dx + line.cells[BETA][cell] * du;
                    }
                }
            });
            debug_assert!(self.face_slots() * lines.comp.face == fdata.len());
        }
        LINE.set(Some(line));
    }
}

impl PhysicsModule for Euler {
    fn components(&self) -> &[ComponentInfo] {
        &self.components
    }

    fn ghost_width(&self) -> i64 {
        sweep::GHOST as i64
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, _t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        match (self.dim, self.multi_material) {
            (1, false) => self.rhs_impl::<0, false>(state, geom, rhs, fluxes),
            (1, true) => self.rhs_impl::<0, true>(state, geom, rhs, fluxes),
            (2, false) => self.rhs_impl::<1, false>(state, geom, rhs, fluxes),
            (2, true) => self.rhs_impl::<1, true>(state, geom, rhs, fluxes),
            (3, false) => self.rhs_impl::<2, false>(state, geom, rhs, fluxes),
            _ => self.rhs_impl::<2, true>(state, geom, rhs, fluxes),
        }
    }

    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        let mut max_rate: f64 = 0.0;
        let inv_dx = geom.dx.map(|h| 1.0 / h);
        self.for_each_cell(state, &state.valid, |_, u| {
            let w = self.primitive(u);
            let (alpha, beta) = self.mixture(u);
            let c = sound_speed_sq(w.rho, w.p, alpha, beta).sqrt();
            let rate: f64 = (0..self.dim).map(|d| (w.velocity[d].abs() + c) * inv_dx[d]).sum();
            max_rate = max_rate.max(rate);
        });
        1.0 / max_rate
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        let mut first: Option<BadCell> = None;
        self.for_each_cell(state, &state.valid, |p, u| {
            if first.is_none() {
                first = self.check_cell(p, u);
            }
        });
        first.map_or(Ok(()), Err)
    }

    fn plot_fields(&self) -> Vec<String> {
        let mut names: Vec<String> = self.components.iter().map(|c| c.name.clone()).collect();
        for axis in AXIS_NAMES.iter().take(self.dim) {
            names.push(format!("{axis}_velocity"));
        }
        names.push("pressure".into());
        names.push("sound_speed".into());
        names
    }

    fn derive_plot_fields(&self, state: &Patch, region: &amr::IndexBox, out: &mut Array4<f64>) {
        let lo = region.lo;
        let ncomp = self.components.len();
        self.for_each_cell(state, region, |p, u| {
            let (i, j, k) = (
                (p[0] - lo[0]) as usize,
                (p[1] - lo[1]) as usize,
                (p[2] - lo[2]) as usize,
            );
            let w = self.primitive(u);
            let (alpha, beta) = self.mixture(u);
            for (c, v) in u.iter().enumerate().take(ncomp) {
                out[[c, k, j, i]] = *v;
            }
            for d in 0..self.dim {
                out[[ncomp + d, k, j, i]] = w.velocity[d];
            }
            out[[ncomp + self.dim, k, j, i]] = w.p;
            out[[ncomp + self.dim + 1, k, j, i]] = sound_speed_sq(w.rho, w.p, alpha, beta).sqrt();
        });
    }

    fn criteria(&self) -> Vec<&'static str> {
        vec!["shock"]
    }

    /// `shock`: a pressure jump between a cell's neighbours on some axis larger than
    /// `threshold` times the smaller of the two (pressure measured from -p_inf), in
    /// compression (negative velocity divergence), the usual shock detector of
    /// shock-capturing AMR codes.
    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        if name != "shock" {
            return None;
        }
        // Pressure from -p_inf (p_inf = beta / (alpha + 1) in mixture parameters) and
        // velocity of every cell of the valid box grown by one, then the test per cell.
        // Computed row by row into one array per quantity (the arithmetic of
        // `primitive`), loops the compiler vectorises: tagging runs on every cell of the
        // coarse levels at every regrid.
        let mut one = [0; 3];
        one[..self.dim].fill(1);
        let region = state.valid.grow(one);
        let n = region.num_cells() as usize;
        let (mut p_shifted, mut velocity) = (vec![0.0; n], vec![0.0; self.dim * n]);
        let data = state.data.as_slice().expect("patch data is contiguous");
        let g = state.grown();
        let gs = g.size().map(|v| v as usize);
        let comp = gs[0] * gs[1] * gs[2];
        let nx = region.size()[0] as usize;
        let (alpha0, beta0) = (self.single.alpha(), self.single.beta());
        let mut ke = vec![0.0; nx];
        let mut at = 0;
        for k in region.lo[2]..=region.hi[2] {
            for j in region.lo[1]..=region.hi[1] {
                let o = ((k - g.lo[2]) as usize * gs[1] + (j - g.lo[1]) as usize) * gs[0]
                    + (region.lo[0] - g.lo[0]) as usize;
                let row = |c: usize| &data[c * comp + o..c * comp + o + nx];
                let rho = row(0);
                ke.fill(0.0);
                for d in 0..self.dim {
                    let vel = &mut velocity[d * n + at..d * n + at + nx];
                    for (((v, e), &m), &r) in vel.iter_mut().zip(ke.iter_mut()).zip(row(1 + d)).zip(rho) {
                        *v = m / r;
                        *e += 0.5 * m * *v;
                    }
                }
                let out = &mut p_shifted[at..at + nx];
                let energy = row(self.energy_index());
                if self.multi_material {
                    let (alpha, beta) = (row(self.dim + 2), row(self.dim + 3));
                    for ((((p, &en), &e), &a), &b) in out.iter_mut().zip(energy).zip(&ke).zip(alpha).zip(beta) {
                        *p = pressure(en - e, a, b) + b / (a + 1.0);
                    }
                } else {
                    for ((p, &en), &e) in out.iter_mut().zip(energy).zip(&ke) {
                        *p = pressure(en - e, alpha0, beta0) + beta0 / (alpha0 + 1.0);
                    }
                }
                at += nx;
            }
        }
        let rs = region.size();
        let strides = [1, rs[0] as usize, (rs[0] * rs[1]) as usize];
        let v = state.valid;
        let mut flags = Vec::with_capacity(v.num_cells() as usize);
        for k in v.lo[2]..=v.hi[2] {
            for j in v.lo[1]..=v.hi[1] {
                let row = region.offset([v.lo[0], j, k]);
                flags.extend((row..row + v.size()[0] as usize).map(|o| {
                    let mut jump: f64 = 0.0;
                    let mut divergence = 0.0;
                    for d in 0..self.dim {
                        let (pl, ph) = (p_shifted[o - strides[d]], p_shifted[o + strides[d]]);
                        let (ul, uh) = (velocity[d * n + o - strides[d]], velocity[d * n + o + strides[d]]);
                        jump = jump.max((ph - pl).abs() / ph.min(pl));
                        divergence += (uh - ul) / (2.0 * geom.dx[d]);
                    }
                    jump > threshold && divergence < 0.0
                }));
            }
        }
        Some(flags)
    }
}
