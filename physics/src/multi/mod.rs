//! Several materials in one domain with sharp interfaces: one level set per material
//! and the Riemann ghost-fluid method (sec. 2.1.1, 2.2 and SI 3 of the paper).
//!
//! Every cell stores every material's state and every material's level set. Material
//! m is present where its level set is negative (never two at once, [`levelset`]);
//! where none is, there is void. Each material's own solver (the Euler module for a
//! gas, the solid module for a solid of the material library, [`phase`]) advances its
//! state on every cell of a patch that m reaches: inside m its real state, outside it
//! ghost values, which the ghost-fluid pass ([`ghost`]) sets from the Riemann problem
//! across the interface ([`riemann`]; a solid's side in [`solid_side`]: normal stress
//! and velocity, and for a solid the tangential traction and velocity), so the solver
//! sees the interface condition through its stencil. The level sets move with
//! their material's velocity (which the ghost values carry on across the interface),
//! by fifth-order WENO in the framework's SSP-RK3 steps; after each step they are
//! reinitialised to signed distances and then the ghost values are set, each a level
//! pass with the ghost cells filled, so that values cross patch boundaries.
//!
//! The method is not conservative: where the interface moves, a cell changes from one
//! material's state to another's. `run_summary.json` reports each material's mass.
//!
//! Components: each material's solver's components as `<material>.<component>`, in
//! the deck's order of the materials, then `levelset_<material>` for each.
//!
//! Heat conducts within each conducting material, not across its interfaces
//! ([`conduction`]).

pub mod cells;
pub mod conduction;
pub mod ghost;
pub mod levelset;
pub mod phase;
pub mod riemann;
pub mod solid_side;

use amr::component::{ComponentInfo, Interpolation, Reflux};
use amr::geometry::IndexBox;
use amr::patch::Patch;
use amr::physics::{BadCell, FaceFluxes, LevelEvent, PatchGeometry, PhysicsModule};
use cells::Cells;
use ndarray::Array4;
use phase::Phase;
use std::sync::Arc;

/// How far (in cells of the patch's level) a material's level set may lie from every
/// cell of a patch's grown box before the patch skips the material: its solver, its
/// level set's motion and its ghost values. Ghost values reach three cells from the
/// interface and the interface moves less than a cell per step, so beyond twelve
/// nothing of the material can matter for many steps.
const ACTIVE_CELLS: f64 = 12.0;

/// The most components a material's solver may have (a scratch array's length).
const MAX_COMPONENTS: usize = 32;

/// Cells within this many cells outside a material whose state is checked and limits
/// the step: the ghost values the material's stencils read.
const CHECKED_CELLS: f64 = 4.0;

/// The multi-material module.
pub struct MultiMaterial {
    dim: usize,
    phases: Vec<Arc<dyn Phase>>,
    /// The first component of each material's state.
    offsets: Vec<usize>,
    /// The component of the first material's level set (the others follow it).
    first_levelset: usize,
    components: Vec<ComponentInfo>,
    /// The pressure of void, and the least normal stress two materials in contact
    /// keep: below it they separate.
    void_pressure: f64,
    /// Reinitialisation passes after each step and after a regrid (each three
    /// pseudo-time steps).
    reinit_passes: [usize; 2],
    plot_names: Vec<String>,
    criteria: Vec<&'static str>,
}

impl MultiMaterial {
    /// A module for `dim` dimensions with `phases` in the deck's order.
    pub fn new(dim: usize, phases: Vec<Arc<dyn Phase>>, void_pressure: f64) -> Self {
        assert!((1..=3).contains(&dim) && !phases.is_empty());
        let mut components = Vec::new();
        let mut offsets = Vec::new();
        for (m, phase) in phases.iter().enumerate() {
            let solver = phase.solver();
            assert!(
                solver.components().len() <= MAX_COMPONENTS,
                "a material with too many components"
            );
            assert_eq!(
                solver.face_slots(),
                solver.components().len(),
                "a material's solver with face values of its own is not supported"
            );
            offsets.push(components.len());
            for c in solver.components() {
                components.push(ComponentInfo {
                    name: format!("{}.{}", phase.name(), c.name),
                    interpolation: match c.interpolation {
                        Interpolation::ConservativeLinear { .. } => Interpolation::ConservativeLinear { group: m },
                        other => other,
                    },
                    ..c.clone()
                });
            }
        }
        let first_levelset = components.len();
        for phase in &phases {
            components.push(ComponentInfo {
                name: format!("levelset_{}", phase.name()),
                reflux: Reflux::None,
                interpolation: Interpolation::UnlimitedLinear,
                reflect_parity: [1.0; 3],
                limiter_noise: 0.0,
            });
        }
        let mut plot_names = vec!["material".to_string()];
        plot_names.extend(phases.iter().map(|p| format!("levelset_{}", p.name())));
        for phase in &phases {
            for name in phase.solver().plot_fields() {
                if !plot_names.contains(&name) {
                    plot_names.push(name);
                }
            }
        }
        let mut criteria: Vec<&'static str> = vec!["interface"];
        for phase in &phases {
            criteria.push(Box::leak(format!("interface_{}", phase.name()).into_boxed_str()));
        }
        for phase in &phases {
            for c in phase.solver().criteria() {
                if !criteria.contains(&c) {
                    criteria.push(c);
                }
            }
        }
        MultiMaterial {
            dim,
            phases,
            offsets,
            first_levelset,
            components,
            void_pressure,
            reinit_passes: [1, 6],
            plot_names,
            criteria,
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    pub fn phases(&self) -> &[Arc<dyn Phase>] {
        &self.phases
    }

    /// The component of material m's level set.
    pub fn levelset(&self, m: usize) -> usize {
        self.first_levelset + m
    }

    /// The material present where the level sets are `phi(m)`: the one negative there
    /// (the most negative, should overlap resolution not have run), or `None` for void.
    fn present(&self, phi: impl Fn(usize) -> f64) -> Option<usize> {
        (0..self.phases.len())
            .filter(|&m| phi(m) < 0.0)
            .min_by(|&a, &b| phi(a).total_cmp(&phi(b)))
    }

    /// The first component of material m's state.
    pub fn offset(&self, m: usize) -> usize {
        self.offsets[m]
    }

    /// The material present in each cell of the grown box (its index, or -1 for void).
    pub fn materials_present(&self, state: &Patch, cells: &Cells) -> Vec<i32> {
        let data = state.data.as_slice().expect("patch data is contiguous");
        let base = self.levelset(0) * cells.len;
        (0..cells.len)
            .map(|o| {
                self.present(|m| data[base + m * cells.len + o])
                    .map_or(-1, |m| m as i32)
            })
            .collect()
    }

    /// Material m's components at flat index `o` of patch storage `data` (components
    /// `len` apart), into `u` (as long as m's state).
    pub fn read_material(&self, data: &[f64], len: usize, m: usize, o: usize, u: &mut [f64]) {
        for (c, v) in u.iter_mut().enumerate() {
            *v = data[(self.offsets[m] + c) * len + o];
        }
    }

    /// Does material m reach the patch (its level set within [`ACTIVE_CELLS`] of some
    /// cell of the grown box)?
    pub fn active(&self, state: &Patch, cells: &Cells, m: usize, geom: &PatchGeometry) -> bool {
        let data = state.data.as_slice().expect("patch data is contiguous");
        let phi = &data[self.levelset(m) * cells.len..(self.levelset(m) + 1) * cells.len];
        let reach = ACTIVE_CELLS * self.dx_min(geom);
        phi.iter().any(|&v| v < reach)
    }

    fn dx_min(&self, geom: &PatchGeometry) -> f64 {
        geom.dx[..self.dim].iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Material m's components of `state` as a patch of their own, for its solver.
    fn material_patch(&self, state: &Patch, m: usize) -> Patch {
        let n = self.phases[m].solver().components().len();
        let len = state.grown().num_cells() as usize;
        let data = state.data.as_slice().expect("patch data is contiguous");
        let storage = data[self.offsets[m] * len..(self.offsets[m] + n) * len].to_vec();
        Patch::with_storage(state.valid, state.ghost, n, storage)
    }

    /// Material m's components of `state` as a patch of their own, with the density
    /// of every cell that m does not occupy (`material`, from [`Self::materials_present`])
    /// zeroed: m's solver then leaves those cells alone in its split step and its
    /// diffusion limit.
    fn own_cells_only(&self, state: &Patch, material: &[i32], m: usize) -> Patch {
        let mut own = self.material_patch(state, m);
        let data = own.data.as_slice_mut().expect("contiguous");
        for (o, &k) in material.iter().enumerate() {
            if k != m as i32 {
                data[o] = 0.0;
            }
        }
        own
    }

    /// Copies material m's patch back into `state`'s valid cells.
    fn store_material(&self, state: &mut Patch, m: usize, own: &Patch) {
        let n = own.ncomp();
        let len = state.grown().num_cells() as usize;
        let off = self.offsets[m];
        let from = own.data.as_slice().expect("patch data is contiguous");
        let to = state.data.as_slice_mut().expect("patch data is contiguous");
        to[off * len..(off + n) * len].copy_from_slice(from);
    }

    /// Calls `f` with each valid cell's flat index and material m's primitive state,
    /// on the cells where m is checked ([`CHECKED_CELLS`]).
    fn for_checked_cells(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        m: usize,
        mut f: impl FnMut(amr::IntVect, &[f64]),
    ) {
        let cells = Cells::of(state.grown());
        let data = state.data.as_slice().expect("patch data is contiguous");
        let n = self.phases[m].solver().components().len();
        let phi = self.levelset(m) * cells.len;
        let reach = CHECKED_CELLS * self.dx_min(geom);
        let mut u = vec![0.0; n];
        for (p, o) in cells.each(state.valid) {
            if data[phi + o] < reach {
                self.read_material(data, cells.len, m, o, &mut u);
                f(p, &u);
            }
        }
    }

    fn reinitialise(&self, state: &mut Patch, geom: &PatchGeometry) {
        let cells = Cells::of(state.grown());
        let valid = state.valid;
        let nm = self.phases.len();
        let base = self.levelset(0);
        let data = state.data.as_slice_mut().expect("patch data is contiguous");
        let block = base * cells.len..(base + nm) * cells.len;
        let mut phis = data[block.clone()].to_vec();
        resolve_overlaps(&mut phis, &cells, cells.bx, nm);
        let reach = ACTIVE_CELLS * self.dx_min(geom);
        for phi in phis.chunks_mut(cells.len) {
            if phi.iter().any(|&v| v < reach) {
                levelset::reinitialise(phi, &cells, valid, self.dim, geom.dx, self.ghost_width() as usize);
            }
        }
        resolve_overlaps(&mut phis, &cells, valid, nm);
        let data = &mut data[block];
        for m in 0..nm {
            for (_, o) in cells.each(valid) {
                data[m * cells.len + o] = phis[m * cells.len + o];
            }
        }
    }

    fn passes(&self, event: LevelEvent) -> usize {
        match event {
            LevelEvent::Stepped { .. } => self.reinit_passes[0],
            LevelEvent::Regridded => self.reinit_passes[1],
        }
    }
}

/// [`levelset::resolve_overlap`] on every cell of `region`: `block` holds the `nm` level
/// sets one after another over `cells`.
fn resolve_overlaps(block: &mut [f64], cells: &Cells, region: IndexBox, nm: usize) {
    let mut values = vec![0.0; nm];
    for (_, o) in cells.each(region) {
        for (m, v) in values.iter_mut().enumerate() {
            *v = block[m * cells.len + o];
        }
        levelset::resolve_overlap(&mut values);
        for (m, v) in values.iter().enumerate() {
            block[m * cells.len + o] = *v;
        }
    }
}

/// For each cell of `region` (flat over `cells`), the materials (bit k for material k)
/// it is in contact with: those whose star state, on some cell of its own material
/// within `reach` cells of it (a box, by one pass per axis along cells of that
/// material), is one of contact (`touching[k]`, from the stage's ghost values; not a
/// release to void, which the Riemann problem gives where they separate). Void cells
/// and cells whose material touches no other have none.
fn contacts(
    material: &[i32],
    touching: &[Option<Vec<bool>>],
    cells: &Cells,
    region: IndexBox,
    dim: usize,
    reach: i64,
) -> Vec<u64> {
    let outer = cells::grown(region, dim, reach);
    let mut mask = vec![0u64; cells.len];
    for (k, flags) in touching.iter().enumerate() {
        if let Some(flags) = flags {
            for (_, o) in cells.each(outer) {
                if flags[o] && material[o] >= 0 {
                    mask[o] |= 1 << k;
                }
            }
        }
    }
    for d in 0..dim {
        let before = mask.clone();
        for (p, o) in cells.each(outer) {
            for s in 1..=reach {
                let step = s as usize * cells.stride[d];
                if p[d] - s >= outer.lo[d] && material[o - step] == material[o] {
                    mask[o] |= before[o - step];
                }
                if p[d] + s <= outer.hi[d] && material[o + step] == material[o] {
                    mask[o] |= before[o + step];
                }
            }
        }
    }
    mask
}

/// How far from an interface each RK stage sets ghost values: the materials' stencil.
fn ghost_reach(module: &MultiMaterial) -> i64 {
    module
        .phases
        .iter()
        .map(|p| p.solver().ghost_width())
        .max()
        .unwrap_or(0)
}

impl PhysicsModule for MultiMaterial {
    fn components(&self) -> &[ComponentInfo] {
        &self.components
    }

    /// The solvers' WENO stencil (3) plus the reach of the stage's ghost values (a star
    /// state and two extension steps).
    fn ghost_width(&self) -> i64 {
        6
    }

    fn rhs(&self, state: &Patch, geom: &PatchGeometry, t: f64, rhs: &mut Array4<f64>, fluxes: &mut FaceFluxes) {
        rhs.fill(0.0);
        for f in fluxes.axes.iter_mut() {
            f.fill(0.0);
        }
        let cells = Cells::of(state.grown());
        let valid = state.valid;
        let nvalid = valid.num_cells() as usize;
        let shape = (rhs.shape()[1], rhs.shape()[2], rhs.shape()[3]);
        let out = rhs.as_slice_mut().expect("rhs is contiguous");
        let material = self.materials_present(state, &cells);
        let mut own_states: Vec<Option<Patch>> = Vec::with_capacity(self.phases.len());
        // Per material, the cells beside it whose star state is one of contact.
        let mut touching: Vec<Option<Vec<bool>>> = vec![None; self.phases.len()];
        for (m, touching) in touching.iter_mut().enumerate() {
            if !self.active(state, &cells, m, geom) {
                own_states.push(None);
                continue;
            }
            let solver = self.phases[m].solver();
            let n = solver.components().len();
            let mut own = self.material_patch(state, m);
            *touching = Some(ghost::fill_stage(self, state, &material, m, geom, &mut own));
            let mut own_rhs = Array4::zeros((n, shape.0, shape.1, shape.2));
            let mut own_fluxes = FaceFluxes::new(&valid, self.dim, n);
            solver.rhs(&own, geom, t, &mut own_rhs, &mut own_fluxes);
            let off = self.offsets[m];
            out[off * nvalid..(off + n) * nvalid].copy_from_slice(own_rhs.as_slice().expect("contiguous"));
            for (all, mine) in fluxes.axes.iter_mut().zip(&own_fluxes.axes) {
                let faces = mine.len() / n;
                let all = all.as_slice_mut().expect("contiguous");
                all[off * faces..(off + n) * faces].copy_from_slice(mine.as_slice().expect("contiguous"));
            }
            own_states.push(Some(own));
        }
        // Each level set m moves with m's velocity carried across its interface (SI eqs.
        // S3.2-S3.3): the velocity of m's own state, which outside m holds the stage's
        // ghost values, whose normal component is the star velocity of the interface's
        // Riemann problem. Inside m within three cells of a contact with another
        // material k (a cell of m beside one of k whose star state is one of contact, not
        // of separation: [`contacts`]), k's ghost velocity instead: two level sets in
        // contact then move with one field, the interface's, and no gap opens between
        // them. Across a void gap, or where the materials separate, each side moves with
        // its own surface, so a gap can open and close.
        let data = state.data.as_slice().expect("contiguous");
        let band = ghost_reach(self) as f64 * self.dx_min(geom);
        let touching = contacts(&material, &touching, &cells, valid, self.dim, ghost_reach(self));
        let phi = |m: usize, o: usize| data[self.levelset(m) * cells.len + o];
        let own_velocity: Vec<Option<Vec<[f64; 3]>>> = own_states
            .iter()
            .enumerate()
            .map(|(m, own)| {
                let own = own.as_ref()?.data.as_slice().expect("contiguous");
                let n = self.phases[m].solver().components().len();
                let mut u = vec![0.0; n];
                let mut velocity = vec![[0.0; 3]; cells.len];
                for (_, o) in cells.each(valid) {
                    for (c, v) in u.iter_mut().enumerate() {
                        *v = own[c * cells.len + o];
                    }
                    velocity[o] = self.phases[m].velocity(&u);
                }
                Some(velocity)
            })
            .collect();
        let mut velocity = vec![vec![0.0; cells.len]; self.dim];
        for m in (0..self.phases.len()).filter(|&m| own_states[m].is_some()) {
            for (_, o) in cells.each(valid) {
                let contact = (material[o] == m as i32)
                    .then(|| {
                        (0..self.phases.len())
                            .filter(|&k| touching[o] & (1 << k) != 0 && own_states[k].is_some())
                            .min_by(|&a, &b| phi(a, o).total_cmp(&phi(b, o)))
                    })
                    .flatten()
                    .filter(|&k| phi(k, o) < band);
                // Beyond the band outside m its state holds no ghost values to speak of:
                // there the velocity of the material present moves phi_m (still far from
                // its zero), and void none; so does it where a ghost velocity is not a
                // number.
                let present = (material[o] >= 0).then_some(material[o] as usize);
                let source = match contact {
                    Some(k) => Some(k),
                    None if phi(m, o) < band => Some(m),
                    None => present,
                };
                let velocity_of =
                    |k: Option<usize>| k.and_then(|k| own_velocity[k].as_ref()).map_or([0.0; 3], |v| v[o]);
                let mut v_o = velocity_of(source);
                if v_o.iter().any(|v| !v.is_finite()) {
                    v_o = velocity_of(present);
                }
                for (d, v) in velocity.iter_mut().enumerate() {
                    v[o] = v_o[d];
                }
            }
            let ls = self.levelset(m);
            levelset::advection_rate(
                &data[ls * cells.len..(ls + 1) * cells.len],
                &velocity,
                &cells,
                valid,
                geom.dx,
                &mut out[ls * nvalid..(ls + 1) * nvalid],
            );
        }
    }

    fn diffusion_rhs(
        &self,
        state: &Patch,
        geom: &PatchGeometry,
        t: f64,
        rhs: &mut Array4<f64>,
        fluxes: &mut FaceFluxes,
    ) {
        conduction::rhs(self, state, geom, t, rhs, fluxes);
    }

    fn diffusion_max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        conduction::max_dt(self, state, geom)
    }

    fn max_dt(&self, state: &Patch, geom: &PatchGeometry) -> f64 {
        let mut rate: f64 = 0.0;
        for m in 0..self.phases.len() {
            let phase = &*self.phases[m];
            self.for_checked_cells(state, geom, m, |_, u| {
                let w = phase.state(u);
                let c = phase.sound_speed(&w);
                let r: f64 = (0..self.dim).map(|d| (w.velocity[d].abs() + c) / geom.dx[d]).sum();
                rate = rate.max(r);
            });
        }
        1.0 / rate
    }

    fn check_state(&self, state: &Patch) -> Result<(), BadCell> {
        // Real cells only: ghost values are reset after every step, and the ones that
        // matter in a step are checked through the real cells they feed.
        let cells = Cells::of(state.grown());
        let data = state.data.as_slice().expect("patch data is contiguous");
        for m in 0..self.phases.len() {
            let ls = self.levelset(m);
            let phase = &*self.phases[m];
            let n = phase.solver().components().len();
            let mut u = vec![0.0; n];
            for (p, o) in cells.each(state.valid) {
                let phi = data[ls * cells.len + o];
                if !phi.is_finite() {
                    return Err(BadCell::new(p, &self.components[ls].name, phi, "not a finite number"));
                }
                if phi >= 0.0 {
                    continue;
                }
                self.read_material(data, cells.len, m, o, &mut u);
                if let Some(c) = u.iter().position(|v| !v.is_finite()) {
                    return Err(BadCell::new(
                        p,
                        &self.components[self.offsets[m] + c].name,
                        u[c],
                        "not a finite number",
                    ));
                }
                let w = phase.state(&u);
                if w.rho.is_nan() || w.rho <= 0.0 {
                    return Err(BadCell::new(
                        p,
                        &self.components[self.offsets[m]].name,
                        w.rho,
                        "not positive",
                    ));
                }
                if !phase.admissible(&w) {
                    return Err(BadCell::new(
                        p,
                        &format!("{}.pressure", phase.name()),
                        w.p,
                        "beyond the material's tension limit (no real sound speed)",
                    ));
                }
            }
        }
        Ok(())
    }

    fn plot_fields(&self) -> Vec<String> {
        self.plot_names.clone()
    }

    /// The fields of the material present in each cell (zero in void), its index
    /// (`material`, -1 for void) and every level set.
    fn derive_plot_fields(&self, state: &Patch, region: &IndexBox, out: &mut Array4<f64>) {
        out.fill(0.0);
        let cells = Cells::of(state.grown());
        let material = self.materials_present(state, &cells);
        let data = state.data.as_slice().expect("patch data is contiguous");
        let here = Cells::of(*region);
        let out = out.as_slice_mut().expect("contiguous");
        for (p, o) in cells.each(*region) {
            let r = here.at(p);
            out[r] = material[o] as f64;
            for m in 0..self.phases.len() {
                out[(1 + m) * here.len + r] = data[(self.levelset(m)) * cells.len + o];
            }
        }
        for m in 0..self.phases.len() {
            let mine = m as i32;
            if !cells.each(*region).any(|(_, o)| material[o] == mine) {
                continue;
            }
            let solver = self.phases[m].solver();
            let names = solver.plot_fields();
            let own = self.material_patch(state, m);
            let s = region.size();
            let mut fields = Array4::zeros((names.len(), s[2] as usize, s[1] as usize, s[0] as usize));
            solver.derive_plot_fields(&own, region, &mut fields);
            let fields = fields.as_slice().expect("contiguous");
            for (f, name) in names.iter().enumerate() {
                let slot = self.plot_names.iter().position(|n| n == name).expect("listed");
                for (p, o) in cells.each(*region) {
                    if material[o] == mine {
                        let r = here.at(p);
                        out[slot * here.len + r] = fields[f * here.len + r];
                    }
                }
            }
        }
    }

    fn level_passes(&self, event: LevelEvent) -> usize {
        self.passes(event) + 1
    }

    /// The reinitialisation passes, then the ghost-fluid pass.
    fn level_pass(
        &self,
        event: LevelEvent,
        pass: usize,
        state: &mut Patch,
        geom: &PatchGeometry,
        _t: f64,
    ) -> Result<(), BadCell> {
        if pass < self.passes(event) {
            self.reinitialise(state, geom);
        } else {
            ghost::populate(self, state, geom);
        }
        Ok(())
    }

    /// Prolonged level sets may overlap where interpolation crossed two interfaces.
    fn after_prolongation(&self, state: &mut Patch, _geom: &PatchGeometry, regions: &[IndexBox]) {
        let cells = Cells::of(state.grown());
        let nm = self.phases.len();
        let base = self.levelset(0);
        let data = state.data.as_slice_mut().expect("patch data is contiguous");
        let block = &mut data[base * cells.len..(base + nm) * cells.len];
        for region in regions {
            resolve_overlaps(block, &cells, *region, nm);
        }
    }

    /// Each material's own split step (a reacting solid's chemistry) on the cells where
    /// it is present: its solver runs on the material's copy with the density of every
    /// other cell set to zero (a cell the chemistry leaves alone, as it does any
    /// unphysical one: outside the material the copy holds ghost values, which must not
    /// react or fail), and only the material's own cells take the result.
    fn split_step(&self, state: &mut Patch, geom: &PatchGeometry, t: f64, dt: f64) -> Result<(), BadCell> {
        let cells = Cells::of(state.grown());
        let material = self.materials_present(state, &cells);
        for m in 0..self.phases.len() {
            if !material.contains(&(m as i32)) {
                continue;
            }
            let mut own = self.own_cells_only(state, &material, m);
            let mine = m as i32;
            self.phases[m].solver().split_step(&mut own, geom, t, dt)?;
            let n = own.ncomp();
            let from = own.data.as_slice().expect("contiguous");
            let off = self.offsets[m];
            let to = state.data.as_slice_mut().expect("contiguous");
            for (_, o) in cells.each(state.valid) {
                if material[o] == mine {
                    for c in 0..n {
                        to[(off + c) * cells.len + o] = from[c * cells.len + o];
                    }
                }
            }
        }
        Ok(())
    }

    fn correct_state(&self, state: &mut Patch, geom: &PatchGeometry, dt: f64) {
        let cells = Cells::of(state.grown());
        for m in 0..self.phases.len() {
            if self.active(state, &cells, m, geom) {
                let mut own = self.material_patch(state, m);
                self.phases[m].solver().correct_state(&mut own, geom, dt);
                self.store_material(state, m, &own);
            }
        }
    }

    /// The mass of each material (`mass_<material>`), the total energy and the
    /// momentum (`momentum_x`, ...): every material's state starts with density and the
    /// momenta.
    fn totals(&self) -> Vec<String> {
        let mut names: Vec<String> = self.phases.iter().map(|p| format!("mass_{}", p.name())).collect();
        names.push("total_energy".into());
        names.extend(["x", "y", "z"].iter().take(self.dim).map(|a| format!("momentum_{a}")));
        names
    }

    /// Each material's share of the cell is its volume fraction from its level set, the
    /// linear ramp `1/2 - phi / h` clamped to [0, 1] over the smallest cell size h
    /// (exact for a plane interface normal to an axis): counting whole cells where the
    /// material is present would jump by a cell layer each time a moving surface crosses
    /// a cell centre. The state there is the material's own, inside it, or its ghost
    /// values (the interface's star state) beside it.
    fn total_densities(&self, state: &Patch, dx: [f64; 3], cell: amr::IntVect, out: &mut [f64]) {
        out.fill(0.0);
        let h = dx[..self.dim].iter().copied().fold(f64::INFINITY, f64::min);
        let nm = self.phases.len();
        for m in 0..nm {
            let fraction = (0.5 - state.get(self.levelset(m), cell) / h).clamp(0.0, 1.0);
            if fraction == 0.0 {
                continue;
            }
            let n = self.phases[m].solver().components().len();
            let u: Vec<f64> = (0..n).map(|c| state.get(self.offsets[m] + c, cell)).collect();
            out[m] += fraction * u[0];
            out[nm] += fraction * self.phases[m].total_energy(&u);
            for d in 0..self.dim {
                out[nm + 1 + d] += fraction * u[1 + d];
            }
        }
    }

    fn criteria(&self) -> Vec<&'static str> {
        self.criteria.clone()
    }

    /// `interface`: cells within `threshold` cells of any interface (|phi| below
    /// threshold dx for some level set), `interface_<material>` of that material's;
    /// a criterion of the materials' solvers (`shock`) where the material it tags is
    /// present.
    fn tag(&self, name: &str, threshold: f64, state: &Patch, geom: &PatchGeometry) -> Option<Vec<bool>> {
        let cells = Cells::of(state.grown());
        let data = state.data.as_slice().expect("patch data is contiguous");
        let band = threshold * self.dx_min(geom);
        let near = |m: usize, o: usize| data[self.levelset(m) * cells.len + o].abs() < band;
        if name == "interface" {
            return Some(
                cells
                    .each(state.valid)
                    .map(|(_, o)| (0..self.phases.len()).any(|m| near(m, o)))
                    .collect(),
            );
        }
        if let Some(m) = self
            .phases
            .iter()
            .position(|p| format!("interface_{}", p.name()) == name)
        {
            return Some(cells.each(state.valid).map(|(_, o)| near(m, o)).collect());
        }
        if !self.criteria.contains(&name) {
            return None;
        }
        let material = self.materials_present(state, &cells);
        let mut flags = vec![false; state.valid.num_cells() as usize];
        for m in 0..self.phases.len() {
            let solver = self.phases[m].solver();
            if !solver.criteria().contains(&name) || !self.active(state, &cells, m, geom) {
                continue;
            }
            let own = self.material_patch(state, m);
            if let Some(tags) = solver.tag(name, threshold, &own, geom) {
                for ((flag, tag), (_, o)) in flags.iter_mut().zip(tags).zip(cells.each(state.valid)) {
                    *flag |= tag && material[o] == m as i32;
                }
            }
        }
        Some(flags)
    }
}
