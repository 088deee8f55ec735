//! A time-dependent inflow boundary (`Inflow([(time, state), ...])`, linear in time
//! between the listed points) in 2-D, on refined levels that touch the inflow face, and
//! across a restart taken in the middle of the ramp.
//!
//! Deck: `inputs/verification/inflow_ramp_2d.ron`. The inflow is supersonic (u = 2 >
//! c <= 1.19) with pressure and velocity held, so the flux through the face is the
//! prescribed state's own, `F(rho) = (rho u, rho u^2 + p, rho u v, u (E + p))`, linear in
//! the prescribed density and therefore linear in time on each segment of the ramp: its
//! time integral is the trapezoid rule, exactly. The interior starts at the ramp's
//! first state, and only an entropy wave (moving at u) carries the change inward, so
//! the gas leaving through the far face keeps that state, and its flux is constant.
//! Between the ramp's kinks the solution is linear in x and t, which WENO and SSP-RK3
//! reproduce exactly, and the deck's plotfile times make the steps land on the kinks:
//! the balance holds to round-off.

use amr::checkpoint::read_checkpoint;
use verification::harness::{plotfile_data_files, run, run_from};

const DECK: &str = "verification/inflow_ramp_2d.ron";
/// The ramp of the deck: (time, density); velocity (2, 0.5) and pressure 1 throughout.
const RAMP: [(f64, f64); 3] = [(0.0, 1.0), (0.1, 2.0), (0.2, 1.5)];
const VELOCITY: [f64; 2] = [2.0, 0.5];
const PRESSURE: f64 = 1.0;
const GAMMA: f64 = 1.4;
const FINAL_TIME: f64 = 0.25;
/// Height of the domain (the inflow face), in y.
const FACE: f64 = 0.25;

/// The x-flux of the conserved components `[rho, rho u, rho v, E]` of the state with
/// density `rho` and the deck's velocity and pressure.
fn x_flux(rho: f64) -> [f64; 4] {
    let [u, v] = VELOCITY;
    let e = PRESSURE / (GAMMA - 1.0) + 0.5 * rho * (u * u + v * v);
    [rho * u, rho * u * u + PRESSURE, rho * u * v, u * (e + PRESSURE)]
}

/// The change of every conserved integral from t = 0 to `FINAL_TIME`: the time integral
/// of the prescribed inflow flux over the face (trapezoids over the ramp's segments, then
/// the last state held) minus the outflow of the initial state through the far face.
fn expected_gain() -> [f64; 4] {
    let mut inflow = [0.0; 4];
    for w in RAMP.windows(2) {
        let ((t0, r0), (t1, r1)) = (w[0], w[1]);
        let (f0, f1) = (x_flux(r0), x_flux(r1));
        for c in 0..4 {
            inflow[c] += 0.5 * (f0[c] + f1[c]) * (t1 - t0);
        }
    }
    let (t_last, r_last) = RAMP[RAMP.len() - 1];
    let (held, out) = (x_flux(r_last), x_flux(RAMP[0].1));
    [0, 1, 2, 3].map(|c| FACE * (inflow[c] + held[c] * (FINAL_TIME - t_last) - out[c] * FINAL_TIME))
}

/// Relative error of the change of each conserved integral over the run against
/// [`expected_gain`] (relative to the expected change), and the number of levels.
fn gain_errors(name: &str, overrides: &[&str]) -> ([f64; 4], usize) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let out = run(DECK, name, &overrides);
    assert_eq!(out.summary.final_time, FINAL_TIME);
    let (first, last) = (&out.integrals[0], &out.integrals[out.integrals.len() - 1]);
    let want = expected_gain();
    let errors = [0, 1, 2, 3].map(|c| {
        let e = ((last[c] - first[c]) - want[c]).abs() / want[c].abs();
        if e.is_nan() {
            f64::INFINITY
        } else {
            e
        }
    });
    eprintln!(
        "{name}: gained {:?}, want {want:?}, relative errors {errors:?}, cells {:?}, steps {:?}",
        [0, 1, 2, 3].map(|c| last[c] - first[c]),
        out.summary.cells_per_level,
        out.summary.steps_per_level
    );
    if let Some(finest) = out.levels.get(2) {
        // The finest level meets the inflow face, but not along all of it, so that
        // coarse-fine boundaries cross the face.
        let (boxes, ny) = (finest.boxes(), finest.geom.domain.size()[1]);
        let on_face: i64 = boxes.iter().filter(|b| b.lo[0] == 0).map(|b| b.size()[1]).sum();
        assert!(
            on_face > 0 && on_face < ny,
            "{on_face} of {ny} fine cells along the face"
        );
    }
    (errors, out.levels.len())
}

/// The mass, momentum and energy that entered through a ramped inflow face equal the
/// time integrals of the prescribed fluxes (computed here from the ramp alone), on one
/// level and with two refined, subcycled levels covering part of the inflow face. On
/// the refined levels the face flux comes from the fine patches' boundary ghost cells,
/// filled at every RK stage of every fine substep: if they saw the boundary state at a
/// coarse time (or at a frozen time) instead of their own, the fine faces would pass a
/// different density and the totals would be off by far more than the bound. Mutations
/// tried once: fine boundary ghost cells filled at the coarse level's old time give
/// 1.3e-3 on three levels (one level unaffected); the boundary state frozen at t = 0
/// gives 1 (nothing gained) on both.
#[test]
fn ramped_inflow_admits_the_time_integral_of_the_prescribed_flux() {
    let (uniform, levels) = gain_errors("inflow-uniform", &["amr.max_level=0"]);
    assert_eq!(levels, 1);
    let (amr, levels) = gain_errors("inflow-amr", &[]);
    assert_eq!(levels, 3, "two refined levels at the inflow face");
    // Measured (relative to each gain): 2.7e-14, 2.6e-14, 2.7e-14, 4.7e-14 on one level,
    // 4.1e-14, 4.0e-14, 4.3e-14, 6.5e-14 on three: round-off of the integrals (about
    // 0.25), about 3e-15 absolute. (Steps that straddled the kinks of the ramp would make
    // 3.2e-6 and 5.3e-7.) Bounds about 2 times the largest.
    for (what, e, bound) in [("one level", uniform, 1e-13), ("3 levels", amr, 1.5e-13)] {
        for (c, name) in ["mass", "x momentum", "y momentum", "energy"].iter().enumerate() {
            assert!(
                e[c] < bound,
                "{what}: {name} gained differs from the inflow integral by {:.3e} (relative)",
                e[c]
            );
        }
    }
}

/// A run restarted from a checkpoint taken in the middle of the inflow ramp (on three
/// levels, the finest at the inflow face) writes plotfiles whose data are byte-identical
/// to the uninterrupted run's: the boundary state is a function of the simulated time
/// alone, which the checkpoint restores exactly. The checkpoint is `chk00040.h5`
/// (t = 0.063, in the ramp's first segment); the restarted run writes the plotfiles of
/// steps 64 to 160. A boundary that counted time from the start of the run (a mutation
/// tried once) makes the first of them differ.
#[test]
fn restart_in_the_middle_of_the_ramp_is_byte_identical() {
    let full = run(DECK, "inflow-restart-full", &[]);
    let chk = full.out_dir.join("chk00040.h5");
    let t = read_checkpoint(&chk).unwrap().hierarchy.levels[0].t_new;
    assert!(
        t > RAMP[0].0 && t < RAMP[1].0,
        "checkpoint at t = {t}, not inside the ramp"
    );
    let cont = run_from(DECK, "inflow-restart-cont", &[], Some(&chk));
    assert_eq!(cont.summary.steps, full.summary.steps);
    assert_eq!(cont.levels.len(), 3);
    let names = |plotfiles: &[String]| -> Vec<String> {
        plotfiles
            .iter()
            .map(|p| {
                std::path::Path::new(p)
                    .file_name()
                    .unwrap()
                    .to_string_lossy()
                    .to_string()
            })
            .collect()
    };
    let (written, all) = (names(&cont.summary.plotfiles), names(&full.summary.plotfiles));
    eprintln!("checkpoint at t = {t}; restarted run wrote {written:?} of {all:?}");
    assert!(written.len() >= 2 && all.ends_with(&written), "{written:?} vs {all:?}");
    for plt in &written {
        let (a, b) = (
            plotfile_data_files(&full.out_dir.join(plt)),
            plotfile_data_files(&cont.out_dir.join(plt)),
        );
        assert_eq!(a.len(), b.len(), "{plt}: a different number of levels");
        for (a, b) in a.iter().zip(&b) {
            let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
            assert!(x == y, "{} differs after the restart", b.display());
        }
    }
}
