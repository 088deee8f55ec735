//! The hooks the framework calls on a physics module, through a whole hierarchy (three
//! levels, subcycled or not, regridding) and the minimal module of
//! `support/advection.rs`, whose answers are exact: conservation of an advected level
//! set with refluxing, the stage time passed to `rhs`, the split source step once per
//! level step over its dt, a split step's failure stopping the step cleanly, level
//! passes with fresh ghost cells after a step and after a regrid, and the correction
//! of exactly the cells refluxing changed.

mod support;

use amr::hierarchy::{Hierarchy, HierarchyError};
use amr::IntVect;
use std::collections::{HashMap, VecDeque};
use support::advection::{Advection, CLOCK, DECAY, FAR, HOPS, PHI, REFLUXED};
use support::{hierarchy_with, run_to};

/// The hierarchy of `hierarchy_with`, in patches of 16 cells, regridded every 2 steps.
fn hierarchy(module: &Advection, subcycling: bool) -> Hierarchy<'_> {
    hierarchy_with(module, subcycling, 2, 2, 16)
}

/// The largest deviation of component `c` from `want` over every valid cell of every
/// level (a NaN counting as infinite).
fn worst(h: &Hierarchy, c: usize, want: f64) -> f64 {
    h.levels
        .iter()
        .flat_map(|l| l.level.patches.iter())
        .flat_map(|p| p.valid.cells().map(move |q| (p.get(c, q) - want).abs()))
        .map(|d| if d.is_nan() { f64::INFINITY } else { d })
        .fold(0.0, f64::max)
}

fn module() -> Advection {
    Advection::new(2, [1.0, 0.5, 0.0], 7.0, 3.0)
}

/// With and without subcycling: the level set's integral is conserved to round-off
/// (refluxing), every cell of every level decays as exp(-k t) to round-off (the split
/// step runs once per step of each level with that step's dt: once per RK stage, or
/// with the coarse dt on fine levels, would be off by a factor of order one), and the
/// hierarchy refined twice and regridded as the circle moved across the periodic x
/// face (where a one-cell stencil once met a nesting error: fine ghost cells beyond a
/// periodic face read coarse ghost cells two cells out).
#[test]
fn the_split_step_runs_once_per_level_step_and_fluxes_are_refluxed() {
    let module = module();
    for subcycling in [true, false] {
        let mut h = hierarchy(&module, subcycling);
        assert_eq!(h.levels.len(), 3, "the circle is refined twice");
        let phi0 = h.composite_integrals()[PHI];
        let dt = 0.5 * h.stable_dt(1.0);
        let t_end = 0.25;
        run_to(&mut h, t_end, dt).unwrap();
        assert!(h.regrids > 0);
        let drift = (h.composite_integrals()[PHI] - phi0).abs();
        let decay = worst(&h, DECAY, (-module.decay_rate * t_end).exp());
        eprintln!("subcycling {subcycling}: phi0 {phi0:e}, drift {drift:e}, decay off by {decay:e}");
        // Measured: 3.1e-16 with subcycling, 1.0e-15 without (phi0 = 0.183); tolerance
        // 3e-15.
        assert!(
            drift < 3e-15,
            "subcycling {subcycling}: phi integral drifts by {drift:e}"
        );
        // Measured: 3.3e-15 and 2.9e-15; tolerance 1e-14, the round-off of the product of
        // the factors.
        assert!(decay < 1e-14, "subcycling {subcycling}: decay off by {decay:e}");
    }
}

/// The clock's source cos(omega t) seen at each stage's time, on every level (fine
/// levels' stages at their own times): for a source of t alone, SSP-RK3's stages at t,
/// t + dt and t + dt/2 with weights 1/6, 1/6, 2/3 are Simpson's rule, fourth order.
/// Were the source evaluated at the step's start for every stage, the error would be
/// first order and thousands of times larger.
#[test]
fn rhs_sees_each_stage_time() {
    let module = module();
    let t_end = 0.5;
    let exact = (module.omega * t_end).sin() / module.omega;
    let errors: Vec<f64> = [0.016, 0.008]
        .iter()
        .map(|&dt| {
            let mut h = hierarchy(&module, true);
            run_to(&mut h, t_end, dt).unwrap();
            worst(&h, CLOCK, exact)
        })
        .collect();
    let order = (errors[0] / errors[1]).log2();
    eprintln!("clock errors {errors:?}, order {order:.3}");
    // Measured: 1.03e-8 and 6.44e-10, order 3.999; bounds: the order within 0.1 of 4,
    // the error 1.3 times the measured one.
    assert!((order - 4.0).abs() < 0.1, "order {order}, errors {errors:?}");
    assert!(errors[1] < 8.5e-10, "error {:e}", errors[1]);
}

/// A split step that cannot advance a cell fails the step: `step_to` reports the level,
/// patch, cell and variable, and the hierarchy is back at its state before the step.
#[test]
fn a_failing_split_step_stops_the_step_and_keeps_the_last_good_state() {
    let mut module = module();
    module.fail_after = 0.1;
    let mut h = hierarchy(&module, true);
    let dt = 0.02;
    let err = run_to(&mut h, 0.2, dt).unwrap_err();
    let HierarchyError::Step(failure) = err else {
        panic!("a step failure, not {err}");
    };
    let bad = failure.bad.expect("the cell is named");
    assert_eq!(bad.variable, "decay");
    let t_good = h.time();
    assert!((t_good - 0.1).abs() < 1e-12, "the last good time {t_good}");
    let decay = worst(&h, DECAY, (-module.decay_rate * t_good).exp());
    assert!(
        decay < 1e-14,
        "the state is the one before the failed step: off by {decay:e}"
    );
}

/// The cells of level `l` (valid cells of its patches, with the patch holding each).
fn level_cells(h: &Hierarchy, l: usize) -> HashMap<IntVect, usize> {
    let patches = &h.levels[l].level.patches;
    let mut cells = HashMap::new();
    for (i, p) in patches.iter().enumerate() {
        cells.extend(p.valid.cells().map(|q| (q, i)));
    }
    cells
}

/// The face neighbours of cell `p` of level `l`, wrapped across the periodic domain.
fn neighbours(h: &Hierarchy, l: usize, p: IntVect) -> Vec<IntVect> {
    let domain = h.geoms[l].domain;
    let mut out = Vec::new();
    for d in 0..2 {
        for side in [-1, 1] {
            let mut q = p;
            let n = domain.hi[d] - domain.lo[d] + 1;
            q[d] = domain.lo[d] + (q[d] + side - domain.lo[d]).rem_euclid(n);
            out.push(q);
        }
    }
    out
}

/// Breadth-first hop counts over the cells of level `l` from `sources` (cells at zero).
fn hops_from(
    h: &Hierarchy,
    l: usize,
    cells: &HashMap<IntVect, usize>,
    sources: Vec<IntVect>,
) -> HashMap<IntVect, usize> {
    let mut hops: HashMap<IntVect, usize> = sources.iter().map(|&p| (p, 0)).collect();
    let mut queue: VecDeque<IntVect> = sources.into();
    while let Some(p) = queue.pop_front() {
        let next = hops[&p] + 1;
        for q in neighbours(h, l, p) {
            if cells.contains_key(&q) && !hops.contains_key(&q) {
                hops.insert(q, next);
                queue.push_back(q);
            }
        }
    }
    hops
}

/// Checks the level passes' hop counts on level `l` against a breadth-first search over
/// the level's cells from those inside the circle: exact within `max` hops, `FAR`
/// beyond, on every cell (the prolonged ghost cells at the level's edge hold `FAR`).
/// Returns how many of them have a count that a search within their own patch would
/// not find (the count crossed a patch boundary).
fn check_hops(h: &Hierarchy, l: usize, max: usize) -> usize {
    let cells = level_cells(h, l);
    let patches = &h.levels[l].level.patches;
    let value = |p: IntVect, c: usize| patches[cells[&p]].get(c, p);
    let inside = |cells: &HashMap<IntVect, usize>| cells.keys().copied().filter(|&p| value(p, PHI) < 0.0).collect();
    let exact = hops_from(h, l, &cells, inside(&cells));
    let own_patch: Vec<HashMap<IntVect, usize>> = (0..patches.len())
        .map(|i| {
            let mine: HashMap<IntVect, usize> = cells.iter().filter(|(_, &j)| j == i).map(|(&p, &j)| (p, j)).collect();
            hops_from(h, l, &mine, inside(&mine))
        })
        .collect();
    let mut crossed = 0;
    for (&p, &patch) in &cells {
        let want = exact.get(&p).filter(|&&n| n <= max);
        assert_eq!(value(p, HOPS), want.map_or(FAR, |&n| n as f64), "level {l}, cell {p:?}");
        crossed += usize::from(want.is_some_and(|n| own_patch[patch].get(&p) != Some(n)));
    }
    crossed
}

/// The level passes after each step count hops across the 16 patches of a single
/// level exactly: the ghost cells are filled before every pass (with one fill before
/// the first pass only, counts could not cross a patch boundary).
#[test]
fn level_passes_after_a_step_see_fresh_ghost_cells() {
    let module = module();
    let mut h = hierarchy_with(&module, true, 0, 2, 8);
    assert_eq!(h.levels[0].level.patches.len(), 16);
    let dt = 0.5 * h.stable_dt(1.0);
    run_to(&mut h, 0.1, dt).unwrap();
    let crossed = check_hops(&h, 0, module.hop_passes);
    eprintln!("{crossed} cells counted across a patch boundary");
    assert!(crossed > 20, "{crossed}");
}

/// After a regrid, the passes run on the rebuilt levels (here the only passes: the
/// module counts no hops after a step), coarse to fine, with ghost cells filled:
/// every level above 0 holds exact hop counts right after the regrid, though its data
/// were copied from the old layout or prolonged (and its ghost cells at the edge
/// prolonged, then set to `FAR` by `after_prolongation`).
#[test]
fn level_passes_run_on_rebuilt_levels_after_a_regrid() {
    let mut module = module();
    module.hops_after_step = false;
    let mut h = hierarchy_with(&module, true, 2, 1000, 8);
    let before: Vec<_> = h.levels.iter().map(|l| l.level.boxes()).collect();
    let dt = 0.5 * h.stable_dt(1.0);
    run_to(&mut h, 0.1, dt).unwrap();
    let t = h.time();
    h.regrid(0, t).unwrap();
    assert_eq!(h.levels.len(), 3);
    for (l, old_boxes) in before.iter().enumerate().skip(1) {
        assert_ne!(&h.levels[l].level.boxes(), old_boxes, "level {l} was rebuilt");
        let crossed = check_hops(&h, l, module.hop_passes);
        eprintln!("level {l}: {crossed} cells counted across a patch boundary");
        assert!(crossed > 20, "level {l}: {crossed}");
    }
}

/// At a regrid, `after_prolongation` sees exactly the new cells that the rebuilt
/// level's old patches did not hold: with no passes at all, the hop counts of every
/// level above 0 are the initial zeros where the old level was and `FAR` elsewhere.
/// (The ghost-cell path: `hop_counts_of_the_finest_level_are_exact_through_steps`.)
#[test]
fn after_prolongation_sees_the_prolonged_cells_of_a_regrid() {
    let mut module = module();
    (module.hops_after_step, module.hops_after_regrid) = (false, false);
    let mut h = hierarchy_with(&module, true, 2, 1000, 8);
    let before: Vec<_> = h.levels.iter().map(|l| l.level.boxes()).collect();
    let dt = 0.5 * h.stable_dt(1.0);
    run_to(&mut h, 0.1, dt).unwrap();
    let t = h.time();
    h.regrid(0, t).unwrap();
    assert_eq!(h.levels.len(), 3);
    for (l, old_boxes) in before.iter().enumerate().skip(1) {
        let (mut old, mut new) = (0, 0);
        for (p, patch) in level_cells(&h, l) {
            let held = old_boxes.iter().any(|b| b.contains(p));
            let want = if held { 0.0 } else { FAR };
            assert_eq!(
                h.levels[l].level.patches[patch].get(HOPS, p),
                want,
                "level {l}, cell {p:?}"
            );
            (old, new) = (old + usize::from(held), new + usize::from(!held));
        }
        eprintln!("level {l}: {old} cells copied, {new} prolonged");
        assert!(old > 100 && new > 100, "level {l}: {old} copied, {new} prolonged");
    }
}

/// Through steps with passes after each and regrids, the hop counts of the finest
/// level of a three-level hierarchy are exact right up to its edge, where the
/// coarse-fine ghost cells hold `FAR` from `after_prolongation` at every fill. (The
/// coarser levels' counts under finer ones are averages of the finer counts after the
/// step, not counts.)
#[test]
fn hop_counts_of_the_finest_level_are_exact_through_steps() {
    let module = module();
    let mut h = hierarchy_with(&module, true, 2, 2, 8);
    let dt = 0.5 * h.stable_dt(1.0);
    run_to(&mut h, 0.1, dt).unwrap();
    assert!(h.regrids > 0);
    assert_eq!(h.levels.len(), 3);
    let crossed = check_hops(&h, 2, module.hop_passes);
    eprintln!("level 2: {crossed} cells counted across a patch boundary");
    assert!(crossed > 20, "{crossed}");
}

/// One level-0 step of a fixed three-level hierarchy (subcycled): the module corrects
/// exactly the cells refluxing changes, once per step of their level: the cells of
/// level l outside level l + 1 that share a face with it, once on level 0 and twice
/// on level 1; no other cell outside the finer level.
#[test]
fn after_reflux_sees_exactly_the_refluxed_cells() {
    let module = module();
    let mut h = hierarchy_with(&module, true, 2, 1000, 16);
    assert_eq!(h.levels.len(), 3);
    h.step_to(0.5 * h.stable_dt(1.0)).unwrap();
    for (l, steps) in [(0, 1.0), (1, 2.0)] {
        let cells = level_cells(&h, l);
        let finer: Vec<_> = h.levels[l + 1].level.boxes().iter().map(|b| b.coarsen(2, 2)).collect();
        let covered = |p: &IntVect| finer.iter().any(|b| b.contains(*p));
        let mut beside = 0;
        for (p, &patch) in cells.iter().filter(|(p, _)| !covered(p)) {
            let next_to_finer = neighbours(&h, l, *p).iter().any(covered);
            let want = if next_to_finer { steps } else { 0.0 };
            beside += usize::from(next_to_finer);
            let got = h.levels[l].level.patches[patch].get(REFLUXED, *p);
            assert_eq!(got, want, "level {l}, cell {p:?}");
        }
        eprintln!("level {l}: {beside} cells beside the finer level");
        assert!(beside > 20);
    }
}
