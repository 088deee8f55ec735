//! Two stiffened-gas materials in 2-D, on one level and on refined, subcycled levels:
//! the Euler module mixes them through advected EOS parameters (`eos_alpha`,
//! `eos_beta`; Shyue, J. Comput. Phys. 142, 1998), which must keep an isolated material
//! interface in pressure and velocity equilibrium (Abgrall, J. Comput. Phys. 125,
//! 1996) at any angle to the grid and across coarse-fine boundaries, and must give the
//! exact star state of the water-air shock tube (Saurel & Abgrall, J. Comput. Phys.
//! 150, 1999) along y on two refined levels.

use apps::run::RunOutcome;
use verification::exact_riemann::{ExactRiemann, GasState};
use verification::harness::{composite_cells, nan_as_infinite, plot_field, run, worst, worst_drift};

/// Plot field `name` on the valid cells of level `l` only (those its patches hold), as
/// `(cell, value)`.
fn level_field(out: &RunOutcome, l: usize, name: &str) -> Vec<(amr::IntVect, f64)> {
    let values = plot_field(out, l, name);
    let level = &out.levels[l];
    let domain = level.geom.domain;
    level
        .patches
        .iter()
        .flat_map(|p| p.valid.cells())
        .map(|q| (q, values[domain.offset(q)]))
        .collect()
}

/// What an interface run measured: the largest relative deviation of pressure and of
/// velocity from the initial uniform values over every valid cell of every level, and
/// the largest relative drift of the mass and energy integrals.
#[derive(Debug)]
struct Equilibrium {
    pressure: f64,
    velocity: f64,
    mass: f64,
    energy: f64,
}

const P0: f64 = 1e5;
const U0: [f64; 2] = [300.0, 200.0];

/// Runs `interface_disc_2d.ron` with `overrides` and measures how far it left
/// equilibrium.
fn interface_run(name: &str, overrides: &[&str]) -> (Equilibrium, Vec<u64>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let out = run("verification/interface_disc_2d.ron", name, &overrides);
    assert_eq!(out.summary.final_time, 1e-3, "the run must end exactly at t");
    let speed = U0[0].hypot(U0[1]);
    let (mut pressure, mut velocity) = (0.0f64, 0.0f64);
    for l in 0..out.levels.len() {
        let p = level_field(&out, l, "pressure");
        pressure = pressure.max(worst(p.iter().map(|(_, v)| (v - P0).abs() / P0)));
        for (d, axis) in ["x_velocity", "y_velocity"].iter().enumerate() {
            let u = level_field(&out, l, axis);
            velocity = velocity.max(worst(u.iter().map(|(_, v)| (v - U0[d]).abs() / speed)));
        }
    }
    // The integrals hold every component: density, the two momenta, total energy and
    // then the mixture parameters (not conserved); `worst_drift` takes energy as the
    // last component, so hand it the conserved ones only.
    let conserved: Vec<Vec<f64>> = out.integrals.iter().map(|v| v[..4].to_vec()).collect();
    let momentum_scale = conserved[0][0] * speed;
    let drift = worst_drift(&conserved, momentum_scale);
    let cells = out.summary.cells_per_level.clone();
    (
        Equilibrium {
            pressure,
            velocity,
            mass: drift[0],
            energy: drift[3],
        },
        cells,
    )
}

/// Checks an interface run against its bounds: `[pressure, velocity, mass, energy]`.
fn check_equilibrium(what: &str, e: &Equilibrium, bound: [f64; 4]) {
    eprintln!("{what}: {e:?}");
    assert!(e.mass < bound[2], "{what}: mass drifts by {:.3e}", e.mass);
    assert!(e.energy < bound[3], "{what}: energy drifts by {:.3e}", e.energy);
    assert!(
        e.pressure < bound[0],
        "{what}: pressure deviates from the uniform value by {:.3e} (relative)",
        e.pressure
    );
    assert!(
        e.velocity < bound[1],
        "{what}: velocity deviates from the uniform value by {:.3e} (relative to the speed)",
        e.velocity
    );
}

/// A disc of stiffened-gas water (density 1000) in air (density 1) at uniform pressure
/// and diagonal velocity, carried across a periodic face on one level: its interface
/// meets the grid at every angle, mixed cells hold every volume fraction, and pressure
/// and velocity stay uniform to round-off while mass and energy are conserved. Water
/// at 1e5 Pa is a hard case: its energy is almost all `beta` (p_inf = 6e8), so a
/// relative inconsistency of 1e-12 between the advected mixture parameters and the
/// energy shows as 3e-8 in pressure. Without the advection flux of `eos_beta` (a
/// mutation tried once) the run stops at step 6 with a pressure of -5e7 Pa.
///
/// Measured: pressure 1.38e-11, velocity 1.8e-14, mass 1.5e-14, energy 1.6e-14 (the
/// run repeats bit for bit); bounds about 3 times that.
#[test]
fn material_interface_stays_in_equilibrium_on_one_level() {
    let (e, cells) = interface_run("interface-uniform", &["amr.max_level=0"]);
    assert_eq!(cells.len(), 1);
    check_equilibrium("one level", &e, [5e-11, 5e-14, 5e-14, 5e-14]);
}

/// The same disc on two refined levels (ratio 2 each) that follow the interface, with
/// subcycling: regrids prolong mixed cells, coarse-fine ghost cells blend two coarse
/// times, refluxing corrects the coarse cells at every coarse-fine face, and still
/// pressure and velocity must stay uniform to round-off on every level, and mass and
/// energy be conserved to round-off. The mixture parameters are refluxed in their
/// quasi-conservative form (flux difference minus phi times the face-velocity
/// difference, `amr::component::Reflux::Advected`); refluxed as non-conserved (not at
/// all, as before that fix) a coarse cell with a trace of water gets an energy
/// correction without the matching `beta` one, and the pressure deviates by 0.60.
///
/// Measured: pressure 2.5e-11, velocity 3.1e-14, mass 5.0e-14, energy 5.8e-14; bounds about 3 times that.
#[test]
fn material_interface_stays_in_equilibrium_on_refined_levels() {
    let (e, cells) = interface_run("interface-amr", &[]);
    assert_eq!(cells.len(), 3, "two refined levels follow the interface");
    check_equilibrium("3 levels", &e, [1e-10, 1e-13, 2e-13, 2e-13]);
}

/// The refined levels kept where they start (no regrid) while the disc moves a third
/// of the box: the interface crosses coarse-fine boundaries on its way out of the
/// refined region, with subcycling and without. Before the mixture parameters were
/// refluxed, this run stopped at step 48 with a pressure below the tension limit.
///
/// Measured: with subcycling pressure 3.3e-11, velocity 2.7e-14, mass 3.8e-14, energy
/// 4.4e-14; without, 5.0e-11, 4.6e-14, 5.6e-14, 6.4e-14; bounds about 3 times that.
#[test]
fn material_interface_crossing_coarse_fine_boundaries_stays_in_equilibrium() {
    for subcycling in [true, false] {
        let name = format!("interface-crossing-{subcycling}");
        let overrides = [
            "amr.regrid_int=100000".to_string(),
            format!("amr.subcycling={subcycling}"),
        ];
        let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
        let (e, cells) = interface_run(&name, &overrides);
        assert_eq!(cells.len(), 3, "two refined levels");
        check_equilibrium(&name, &e, [1e-10, 1e-13, 2e-13, 2e-13]);
    }
}

/// The water-air shock tube (`interface_water_air_y.ron`) along y on two refined levels
/// (shock, density-gradient and pressure-gradient criteria, subcycling): on the
/// composite grid the star region, from the water rarefaction's tail to the air shock
/// and across the material interface, holds the exact star pressure and velocity
/// (Saurel & Abgrall's p* = 1.419e7 Pa, u* = 482.6 m/s), and nothing moves across x.
/// The star pressure is small against water's p_inf = 6e8 Pa, so a relative error of
/// the water's energy shows forty times larger in p: the pressure tolerance is the
/// loose one. Without the `phi du/dx` term of the mixture parameters' equation (a
/// mutation tried once) the mean star pressure comes out 1.6e8 Pa; with `eos_alpha`,
/// `eos_beta` refluxed as if conserved (without the face-velocity term of their
/// reflux) 1.4104e7 Pa, -6e-3 from the table.
#[test]
fn water_air_shock_tube_along_y_on_refined_levels() {
    let (t, y0) = (240e-6, 0.7);
    let water = GasState {
        rho: 1000.0,
        u: 0.0,
        p: 1e9,
        gamma: 4.4,
        p_inf: 6e8,
    };
    let air = GasState {
        rho: 50.0,
        u: 0.0,
        p: 1e5,
        gamma: 1.4,
        p_inf: 0.0,
    };
    let exact = ExactRiemann::new(water, air);
    let (p_star, u_star) = (exact.p_star(), exact.u_star());
    // The exact solver reproduces the published values to their four digits.
    assert!(
        (p_star / 1.419e7 - 1.0).abs() < 5e-4 && (u_star / 482.6 - 1.0).abs() < 2e-4,
        "exact p* = {p_star}, u* = {u_star}"
    );

    let out = run("verification/interface_water_air_y.ron", "water-air-y", &[]);
    assert_eq!(out.summary.final_time, t, "the run must end exactly at t");
    assert_eq!(out.levels.len(), 3, "two refined levels");
    // Star region: from 0.03 m past the rarefaction's tail (the coarse level resolves
    // the fan's end over about 6 cells) to 4 finest cells before the shock.
    let edges = exact.wave_edges();
    let (lo, hi) = (y0 + edges[1] * t + 0.03, y0 + edges[3] * t - 0.005);
    let fields: Vec<[Vec<f64>; 3]> = (0..out.levels.len())
        .map(|l| {
            [
                plot_field(&out, l, "pressure"),
                plot_field(&out, l, "y_velocity"),
                plot_field(&out, l, "x_velocity"),
            ]
        })
        .collect();
    let (mut dp, mut du, mut ux) = (0.0f64, 0.0f64, 0.0f64);
    let (mut mean_p, mut mean_u, mut area) = (0.0, 0.0, 0.0);
    let mut per_level = [0usize; 3];
    for (l, q) in composite_cells(&out.levels) {
        let geom = &out.levels[l].geom;
        let o = geom.domain.offset(q);
        let [p, u, v] = [0, 1, 2].map(|f| fields[l][f][o]);
        ux = ux.max(nan_as_infinite(v.abs()));
        let h = geom.dx()[1];
        let y = geom.prob_lo[1] + (q[1] as f64 + 0.5) * h;
        if y > lo && y < hi {
            dp = dp.max(nan_as_infinite((p / p_star - 1.0).abs()));
            du = du.max(nan_as_infinite((u / u_star - 1.0).abs()));
            let a = h * geom.dx()[0];
            mean_p += p * a;
            mean_u += u * a;
            area += a;
            per_level[l] += 1;
        }
    }
    let (mean_p, mean_u) = (mean_p / area, mean_u / area);
    eprintln!(
        "water-air along y: cells per level {:?}; star region y in [{lo:.4}, {hi:.4}], \
         composite cells per level {per_level:?}: max |p/p* - 1| {dp:.3e}, max |u/u* - 1| \
         {du:.3e}; mean p {mean_p:.6e} (table 1.419e7), mean u {mean_u:.5} (table 482.6); \
         max |u_x| {ux:e}",
        out.summary.cells_per_level
    );
    assert!(per_level[0] > 0 && per_level[2] > 0, "the star region spans the levels");
    // Measured: every composite cell of the star region within 9.54e-3 of p* and
    // 1.85e-4 of u* (the largest errors at the coarse end of the rarefaction); the
    // volume means 1.418549e7 Pa and 482.6135 m/s, -3.2e-4 and +2.8e-5 from the table
    // (which rounds to 3.5e-4 and 1e-4). Bounds 1.25 to 1.8 times the measured values.
    assert!(
        dp < 1.2e-2 && du < 2.3e-4,
        "star state off: p by {dp:.3e}, u by {du:.3e}"
    );
    let (mean_dp, mean_du) = (mean_p / 1.419e7 - 1.0, mean_u / 482.6 - 1.0);
    assert!(
        mean_dp.abs() < 4e-4 && mean_du.abs() < 5e-5,
        "mean star state p {mean_p} ({mean_dp:+.2e} from the table), u {mean_u} ({mean_du:+.2e})"
    );
    // The x direction sees uniform data: its flux differences are exactly zero.
    assert_eq!(ux, 0.0, "transverse velocity");
}
