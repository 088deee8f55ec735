//! The `shock` refinement criterion of the compressible-flow module against its
//! definition written out cell by cell from `Euler::primitive`: a pressure jump (from
//! -p_inf) between a cell's neighbours on some axis above the threshold times the
//! smaller of the two, in compression. One and two materials (air and water, whose
//! p_inf makes the shift matter).

use amr::patch::Patch;
use amr::physics::{PatchGeometry, PhysicsModule};
use amr::IndexBox;
use physics::euler::eos::StiffenedGas;
use physics::euler::{Euler, Primitive};

const AIR: StiffenedGas = StiffenedGas { gamma: 1.4, p_inf: 0.0 };
const WATER: StiffenedGas = StiffenedGas {
    gamma: 4.4,
    p_inf: 6.0e8,
};

/// A 2-D patch whose state has a converging shock along x and a shear along y; with
/// two materials, water in the middle columns.
fn patch(euler: &Euler, two_materials: bool) -> (Patch, Vec<StiffenedGas>) {
    let valid = IndexBox::new([0, 0, 0], [15, 11, 0]);
    let mut p = Patch::new(valid, [3, 3, 0], euler.components().len());
    let mut materials = Vec::new();
    for q in p.grown().cells() {
        let material = if two_materials && (5..=9).contains(&q[0]) {
            WATER
        } else {
            AIR
        };
        let behind = q[0] < 7;
        let w = Primitive {
            rho: if behind { 2.5 } else { 1.0 } + 0.01 * q[1] as f64,
            velocity: [if behind { 1.0 } else { -0.2 }, 0.05 * (q[0] as f64).sin(), 0.0],
            p: if behind { 4.0e5 } else { 1.0e5 } * (1.0 + 0.02 * q[1] as f64),
        };
        for (c, v) in euler.conserved(&w, &material).into_iter().enumerate() {
            p.set(c, q, v);
        }
        materials.push(material);
    }
    (p, materials)
}

/// The criterion cell by cell, from the primitive state of each neighbour.
fn reference(euler: &Euler, p: &Patch, materials: &[StiffenedGas], threshold: f64, dx: [f64; 3]) -> Vec<bool> {
    let grown = p.grown();
    let state = |q: [i64; 3]| {
        let u: Vec<f64> = (0..euler.components().len()).map(|c| p.get(c, q)).collect();
        let w = euler.primitive(&u);
        let m = materials[grown.offset(q)];
        let (alpha, beta) = (m.alpha(), m.beta());
        (w.p + beta / (alpha + 1.0), w.velocity)
    };
    p.valid
        .cells()
        .map(|q| {
            let (mut jump, mut divergence): (f64, f64) = (0.0, 0.0);
            for d in 0..2 {
                let (mut lo, mut hi) = (q, q);
                lo[d] -= 1;
                hi[d] += 1;
                let ((pl, ul), (ph, uh)) = (state(lo), state(hi));
                jump = jump.max((ph - pl).abs() / ph.min(pl));
                divergence += (uh[d] - ul[d]) / (2.0 * dx[d]);
            }
            jump > threshold && divergence < 0.0
        })
        .collect()
}

#[test]
fn shock_criterion_matches_its_cell_by_cell_definition() {
    let geom = PatchGeometry {
        dim: 2,
        dx: [0.01, 0.02, 1.0],
        prob_lo: [0.0; 3],
    };
    for two_materials in [false, true] {
        let materials: &[StiffenedGas] = if two_materials { &[AIR, WATER] } else { &[AIR] };
        let euler = Euler::new(2, materials);
        let (p, per_cell) = patch(&euler, two_materials);
        // 1e-3 lies between the shock's jump inside the water measured from -p_inf
        // (5e-4) and measured with a wrong shift, so it tells the shift apart.
        for threshold in [1e-3, 0.1, 0.5, 2.0] {
            let flags = euler
                .tag("shock", threshold, &p, &geom)
                .expect("the module has `shock`");
            let expected = reference(&euler, &p, &per_cell, threshold, geom.dx);
            assert_eq!(flags, expected, "two materials: {two_materials}, threshold {threshold}");
            if threshold == 0.1 {
                assert!(
                    flags.iter().any(|&f| f) && flags.iter().any(|&f| !f),
                    "both outcomes occur"
                );
            }
        }
    }
    assert!(Euler::new(2, &[AIR])
        .tag("no such criterion", 0.1, &patch(&Euler::new(2, &[AIR]), false).0, &geom)
        .is_none());
}
