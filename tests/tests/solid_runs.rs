//! Solid runs on adaptive hierarchies (issue #18): restart and thread-count byte
//! identity and conservation with refluxing in 2-D on three subcycled levels, and, in
//! uniaxial strain on two levels, shock melting where the Hugoniot temperature passes
//! the melt temperature, Johnson-Cook strain hardening, and the temperature behind an
//! elastic-plastic shock; and sound in molten aluminium at the bulk speed. Every
//! expected value is computed here from the material's parameters with textbook
//! formulas ([`ByHand`], [`johnson_cook`]) or from the jump conditions
//! ([`PistonSolution`]), not by the library code the runs use.

use amr::level::Level;
use apps::run::RunOutcome;
use physics::materials::eos::{ColdCurve, EosModel};
use physics::materials::load_material;
use physics::materials::strength::{JohnsonCook, Melt, ShearModulus, Strength, YieldModel};
use physics::materials::thermal::SpecificHeat;
use physics::materials::Material;
use std::path::Path;
use verification::elastoplastic::PistonSolution;
use verification::harness::{
    composite_cells, composite_field_1d, crossing, input, mean_over, plot_field, plotfile_data_files, run, run_from,
    worst_drift,
};

/// The 2-D periodic aluminium deck with a moving disc, three levels (ratios 2, 2),
/// subcycled: checkpoints every 3 steps, plotfiles every 4, 12 steps.
const AMR_DECK: &str = "verification/solid_amr_2d.ron";
/// Aluminium at 1850 m/s onto a wall (above the shock-melting threshold).
const MELT_DECK: &str = "verification/solid_melt_piston.ron";
/// Aluminium (Johnson-Cook) at 400 m/s onto a wall, fixed step.
const JC_DECK: &str = "verification/solid_jc_piston.ron";
/// The paper's aluminium EOS and caloric model, perfectly plastic, at 400 m/s.
const TEMPERATURE_DECK: &str = "verification/solid_temperature_plate.ron";
/// A velocity slab in a bar of molten aluminium (4.48 GPa at the reference density).
const LIQUID_DECK: &str = "verification/solid_liquid_pulse.ron";

/// `f()` on a rayon pool of `threads` threads (the run's patches advance on it).
fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Asserts that the data files of plotfile `name` are the same bytes in two output
/// directories, and that the plotfile has at least two levels.
fn assert_same_plotfile(a: &Path, b: &Path, name: &str, what: &str) {
    let (files_a, files_b) = (plotfile_data_files(&a.join(name)), plotfile_data_files(&b.join(name)));
    assert_eq!(files_a.len(), files_b.len(), "{what}: {name} has other levels");
    assert!(files_a.len() >= 5, "{what}: {name} has fewer than two levels");
    for (x, y) in files_a.iter().zip(&files_b) {
        let (bx, by) = (
            std::fs::read(x).unwrap_or_else(|e| panic!("{}: {e}", x.display())),
            std::fs::read(y).unwrap_or_else(|e| panic!("{}: {e}", y.display())),
        );
        assert!(bx == by, "{what}: {} differs from {}", y.display(), x.display());
    }
}

/// Asserts that two final hierarchies have the same boxes and the same bits.
fn assert_same_state(a: &RunOutcome, b: &RunOutcome, what: &str) {
    assert_eq!(a.levels.len(), b.levels.len(), "{what}: level count");
    for (l, (la, lb)) in a.levels.iter().zip(&b.levels).enumerate() {
        assert_eq!(la.boxes(), lb.boxes(), "{what}: level {l} boxes");
        for (p, q) in la.patches.iter().zip(&lb.patches) {
            assert!(p.data == q.data, "{what}: level {l} patch {} differs", p.valid);
        }
    }
}

/// The largest plot field `name` over every valid cell of every level.
fn largest(out: &RunOutcome, name: &str) -> f64 {
    (0..out.levels.len())
        .flat_map(|l| plot_field(out, l, name))
        .filter(|v| !v.is_nan())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Checks that the 2-D deck did what it is for: three levels at the end, and plastic
/// flow (plastic strain above 5 %, cells still yielding in the last step).
fn assert_amr_and_plastic(out: &RunOutcome, what: &str) {
    assert_eq!(out.levels.len(), 3, "{what}: three levels");
    let eps = largest(out, "plastic_strain");
    let rate = largest(out, "plastic_strain_rate");
    eprintln!("{what}: largest plastic strain {eps:.3e}, largest plastic strain rate {rate:.3e} /s");
    assert!(eps > 0.05 && rate > 0.0, "{what}: the deck must yield");
}

/// A restarted 2-D solid run (JC aluminium, three subcycled levels regridded every 2
/// steps, plastic flow around a moving disc) writes the same plotfile bytes as the
/// uninterrupted run, with 1 and with 2 threads: the checkpoint holds every component
/// the continuation needs (the stress, the plastic strain and athermal energies, the
/// plastic strain rate and the localization latch) and the hierarchy. The run is
/// checkpointed at step 6 of 12 and the plotfiles of steps 8 and 12 are compared file
/// by file, and the final in-memory states bit by bit.
#[test]
fn a_solid_restart_is_byte_identical_with_one_and_two_threads() {
    let full = in_pool(2, || run(AMR_DECK, "solid-restart-full", &[]));
    assert_eq!(full.summary.steps, 12);
    assert_amr_and_plastic(&full, "solid restart, full run");
    let checkpoint = full.out_dir.join("chk00006.h5");
    assert!(checkpoint.is_file(), "no {}", checkpoint.display());
    for threads in [1, 2] {
        let name = format!("solid-restart-continued-{threads}");
        let cont = in_pool(threads, || run_from(AMR_DECK, &name, &[], Some(&checkpoint)));
        assert_eq!(cont.summary.threads, threads);
        assert_eq!(cont.summary.steps, 12);
        let what = format!("solid restart with {threads} threads");
        for plt in ["plt00008", "plt00012"] {
            assert_same_plotfile(&full.out_dir, &cont.out_dir, plt, &what);
        }
        assert!(
            !cont.out_dir.join("plt00004").exists(),
            "{what}: no plotfile before the restart"
        );
        assert_same_state(&full, &cont, &what);
    }
}

/// The same 2-D solid run with 1 and with 2 threads: the same boxes on every level
/// (tagging on the module's von Mises criterion, clustering), the same bits in every
/// patch (predictor, plastic corrector, subcycling, refluxing) and the same plotfile
/// bytes at steps 4, 8 and 12.
#[test]
fn a_solid_amr_run_is_byte_identical_with_one_and_two_threads() {
    let one = in_pool(1, || run(AMR_DECK, "solid-threads-1", &[]));
    let two = in_pool(2, || run(AMR_DECK, "solid-threads-2", &[]));
    assert_eq!((one.summary.threads, two.summary.threads), (1, 2));
    assert_amr_and_plastic(&two, "solid threads");
    for plt in ["plt00004", "plt00008", "plt00012"] {
        assert_same_plotfile(&one.out_dir, &two.out_dir, plt, "solid, 1 vs 2 threads");
    }
    assert_same_state(&one, &two, "solid, 1 vs 2 threads");
}

/// Conservation across a moving hierarchy of a solid: the periodic 2-D deck for 24
/// steps (three levels, ratios 2 and 2, subcycled, regridded every 2 steps; the disc's
/// waves and its yielding rim cross coarse-fine boundaries). Mass, both momenta and
/// total energy over the composite grid stay constant to round-off with refluxing:
/// the plastic corrector and the stress sources touch neither (they act on the stress,
/// the plastic strain and the athermal energies, which are not conserved and are not
/// checked). Momentum is measured against the total mass times the disc's speed.
/// Measured: mass 4.8e-15, momentum 6.1e-16 (x) and 3.0e-16 (y), energy 5.2e-15
/// (relative); bounds 2e-14, 3e-15 and 2e-14.
#[test]
fn a_solid_amr_run_conserves_mass_momentum_and_energy() {
    let out = run(
        AMR_DECK,
        "solid-conservation",
        &[
            "time.max_steps=24".into(),
            "output.checkpoint_every_steps=None".into(),
            "output.plot_every_steps=None".into(),
        ],
    );
    assert_eq!(out.summary.steps, 24);
    assert_amr_and_plastic(&out, "solid conservation");
    let dim = out.levels[0].geom.dim;
    // density, x and y momentum, total energy: the conserved components.
    let conserved: Vec<Vec<f64>> = out.integrals.iter().map(|v| v[..dim + 2].to_vec()).collect();
    assert_eq!(conserved.len(), 25, "the initial state and 24 steps");
    let speed = 300f64.hypot(150.0);
    let drift = worst_drift(&conserved, conserved[0][0] * speed);
    for (name, d, bound) in [
        ("mass", drift[0], 2e-14),
        ("x momentum", drift[1], 3e-15),
        ("y momentum", drift[2], 3e-15),
        ("energy", drift[3], 2e-14),
    ] {
        eprintln!("solid conservation: {name} drift {d:.2e} (bound {bound:e})");
        assert!(d < bound, "{name} drifts by {d:e}");
    }
}

/// The paper's Mie-Gruneisen EOS and its caloric EOS, coded here from the textbook
/// forms, not from the library's: about the linear `Us = c0 + s up` Hugoniot,
/// `p = p_H(rho) + Gamma0 rho (e - e_H(rho))` with `eta = 1 - rho0/rho`,
/// `p_H = rho0 c0^2 eta / (1 - s eta)^2` and `e_H = p_H eta / (2 rho0)`; the isentrope
/// through the ambient state integrated as `de/drho = p / rho^2` (RK4), on which the
/// temperature is `T0 (rho/rho0)^Gamma0` (`dT/T = Gamma0 drho/rho`); and
/// `T = T0 (rho/rho0)^Gamma0 + (e - e_s(rho) - e_athermal) / Cv` (constant `Cv`).
struct ByHand {
    rho0: f64,
    c0: f64,
    s: f64,
    gamma0: f64,
    t0: f64,
    cv: f64,
}

/// A hydrodynamic shock from the ambient state.
struct HydroShock {
    /// Shock speed relative to the unshocked material, m/s.
    us: f64,
    rho: f64,
    p: f64,
    temperature: f64,
}

impl ByHand {
    /// The parameters of `material` (Mie-Gruneisen about ambient at zero energy,
    /// temperature from the ambient isentrope, constant `Cv`).
    fn of(material: &Material) -> Self {
        let EosModel::MieGruneisen(mg) = &material.eos else {
            panic!("{} is not Mie-Gruneisen", material.name)
        };
        assert_eq!(mg.cold_curve, ColdCurve::Isentrope);
        assert_eq!(mg.e0, 0.0);
        let SpecificHeat::Constant(cv) = material.thermal.specific_heat else {
            panic!("{} has no constant Cv", material.name)
        };
        ByHand {
            rho0: mg.rho0,
            c0: mg.c0,
            s: mg.s,
            gamma0: mg.gamma0,
            t0: material.thermal.reference_temperature,
            cv,
        }
    }

    fn pressure(&self, rho: f64, e: f64) -> f64 {
        let eta = 1.0 - self.rho0 / rho;
        let p_h = self.rho0 * self.c0 * self.c0 * eta / (1.0 - self.s * eta).powi(2);
        let e_h = p_h * eta / (2.0 * self.rho0);
        p_h + self.gamma0 * rho * (e - e_h)
    }

    /// Energy on the ambient isentrope at `rho >= rho0`.
    fn isentrope_energy(&self, rho: f64) -> f64 {
        assert!(rho >= self.rho0, "compressed states only: {rho}");
        let n = 200;
        let h = (rho - self.rho0) / n as f64;
        let f = |r: f64, e: f64| self.pressure(r, e) / (r * r);
        let (mut r, mut e) = (self.rho0, 0.0);
        for _ in 0..n {
            let k1 = f(r, e);
            let k2 = f(r + 0.5 * h, e + 0.5 * h * k1);
            let k3 = f(r + 0.5 * h, e + 0.5 * h * k2);
            let k4 = f(r + h, e + h * k3);
            e += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            r += h;
        }
        e
    }

    /// Temperature at density `rho` and specific internal energy `e` of which
    /// `athermal` (the elastic and plastic athermal energies) is not heat.
    fn temperature(&self, rho: f64, e: f64, athermal: f64) -> f64 {
        self.t0 * (rho / self.rho0).powf(self.gamma0) + (e - self.isentrope_energy(rho) - athermal) / self.cv
    }

    /// The shock from ambient (at rest, `p = e = 0`) at particle velocity `up`: mass
    /// and momentum give `rho = rho0 Us / (Us - up)`, `p = rho0 Us up`, energy
    /// `e = up^2 / 2`.
    fn shock(&self, up: f64) -> HydroShock {
        let us = self.c0 + self.s * up;
        let rho = self.rho0 * us / (us - up);
        let e = 0.5 * up * up;
        HydroShock {
            us,
            rho,
            p: self.rho0 * us * up,
            temperature: self.temperature(rho, e, 0.0),
        }
    }
}

/// The material file `name` of `inputs/materials/`.
fn material(name: &str) -> Material {
    load_material(&input(&format!("materials/{name}.ron"))).unwrap_or_else(|e| panic!("{e}"))
}

/// Bisection for the root of an increasing `f` in `[lo, hi]`.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) < 0.0 && f(hi) > 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A composite 1-D profile: `(x_lo, x_hi, value)` per cell, in increasing x.
type Profile = Vec<(f64, f64, f64)>;

/// Shock melting in a run. The melt threshold is computed by hand for the paper's
/// aluminium (aluminum.ron: constant melt temperature 933.47 K): the hydrodynamic
/// Hugoniot temperature ([`ByHand`]) reaches it at a particle velocity of 1766.0 m/s
/// (38.1 GPa). (The strength barely moves the Hugoniot there: the Johnson-Cook
/// thermal softening has taken the flow stress to 20 % of A near 880 K and to zero
/// at melt, against 35 GPa of pressure.) The melt deck runs at 1850 m/s (+4.8 %,
/// Hugoniot 1004.64 K) and at 1700 m/s (-3.7 %, 881.08 K), in the wall's frame, on
/// two levels.
///
/// Above the threshold every cell of the shocked plateau (the middle half between the
/// wall and the front, away from the wall-heating cells and the front) is an inviscid
/// liquid: deviatoric stress and elastic athermal energy exactly zero, and the normal
/// stress exactly the pressure; the plateau has the hydrodynamic Hugoniot's pressure
/// (to 5e-5; measured 1.2e-5), density (to 1e-5; measured 5e-7) and temperature, and
/// the front is where `Us - up` puts it (within a fine cell; measured +0.10). Below it
/// no plateau cell is molten (each holds elastic athermal energy) and the plateau
/// temperature is under the melt temperature. The plateau temperatures are the
/// Hugoniot's to 1.2 K, and to 0.2 K once the heat a solid keeps as elastic athermal
/// energy is taken off (none in the liquid; 0.97 K, 867 J/kg, in the solid, though its
/// deviatoric stress is down to a few MPa: the corrector's plastic work at the
/// end-of-stage flow stress leaves less than the predictor put in while the flow
/// stress softens); measured 1004.70 K (+0.06 K) and 880.16 K (-0.92 K; +0.05 K). In
/// both runs, cell by cell over the whole shocked region (the wall-heated cells
/// included: the two next to the wall melt in the slower run), a cell is molten
/// exactly where its temperature is at or above the melt temperature; that includes
/// the coarse cells at the coarse-fine face, which refluxing changes after the last
/// stage's plastic corrector and the module corrects again (without that, a molten
/// one held -0.26 MPa of deviatoric stress at the end of the step).
#[test]
fn shock_melting_happens_where_the_hugoniot_temperature_passes_the_melt_temperature() {
    let al = material("aluminum");
    let strength = al.strength.as_ref().expect("aluminium has strength");
    let Melt::Constant(tm) = strength.melt else {
        panic!("aluminum.ron has a constant melt temperature")
    };
    let hand = ByHand::of(&al);
    let up_melt = bisect(|up| hand.shock(up).temperature - tm, 500.0, 4000.0);
    eprintln!(
        "aluminium: the Hugoniot temperature reaches the melt temperature {tm} K at up = {up_melt:.1} m/s, \
         p = {:.4e} Pa",
        hand.shock(up_melt).p
    );
    for (up, molten) in [(1850.0, true), (1700.0, false)] {
        assert!((up / up_melt - 1.0).abs() > 0.03 && (up > up_melt) == molten);
        let exact = hand.shock(up);
        let label = format!("aluminium at {up} m/s");
        let out = run(
            MELT_DECK,
            &format!("solid-melt-{up}"),
            &[format!("initial.background.velocity=[{:e}]", -up)],
        );
        assert_eq!(out.levels.len(), 2, "{label}: two levels");
        let time = out.summary.final_time;
        let x_front = (exact.us - up) * time;
        let fine_dx = out.levels[1].geom.dx()[0];
        let field = |name: &str| composite_field_1d(&out, name);
        let (temperature, stress, elastic) = (
            field("temperature"),
            field("dev_stress_xx"),
            field("rho_elastic_energy"),
        );
        let (pressure, normal) = (field("pressure"), field("stress_xx"));
        let is_molten = |i: usize| stress[i].2 == 0.0 && elastic[i].2 == 0.0;
        let centre = |i: usize| 0.5 * (temperature[i].0 + temperature[i].1);
        let (a, b) = (0.25 * x_front, 0.75 * x_front);
        let plateau: Vec<usize> = (0..temperature.len())
            .filter(|&i| temperature[i].0 >= a && temperature[i].1 <= b)
            .collect();
        let t_plateau = mean_over(&temperature, a, b, 8);
        // The heat a solid plateau keeps as elastic athermal energy (none in a liquid).
        let stored = mean_over(&elastic, a, b, 8) / mean_over(&field("density"), a, b, 8) / hand.cv;
        eprintln!(
            "{label}: plateau temperature {t_plateau:.2} K (Hugoniot {:.2} K, {:.2} K less the {stored:.3} K kept as \
             elastic athermal energy; melt {tm} K), {} plateau cells",
            exact.temperature,
            exact.temperature - stored,
            plateau.len()
        );
        assert!(
            (t_plateau - exact.temperature).abs() < 1.2,
            "{label}: plateau temperature"
        );
        assert!(
            (t_plateau - (exact.temperature - stored)).abs() < 0.2,
            "{label}: plateau temperature less the stored elastic energy"
        );
        for &i in &plateau {
            assert_eq!(is_molten(i), molten, "{label}: cell at {:e} m", centre(i));
        }
        // Cell by cell behind the front: molten exactly where T >= Tm.
        let shocked: Vec<usize> = (0..temperature.len())
            .filter(|&i| temperature[i].1 < x_front - 4.0 * fine_dx)
            .collect();
        let melted: Vec<f64> = shocked.iter().filter(|&&i| is_molten(i)).map(|&i| centre(i)).collect();
        eprintln!(
            "{label}: {} of {} shocked cells molten; the solid ones from {:?} m",
            melted.len(),
            shocked.len(),
            shocked.iter().find(|&&i| !is_molten(i)).map(|&i| centre(i))
        );
        for &i in &shocked {
            assert_eq!(
                is_molten(i),
                temperature[i].2 >= tm,
                "{label}: cell at {:e} m (size {:e}), T = {} K, S_xx {:e} Pa, rho e_el {:e}",
                centre(i),
                temperature[i].1 - temperature[i].0,
                temperature[i].2,
                stress[i].2,
                elastic[i].2
            );
        }
        if molten {
            let p_plateau = mean_over(&pressure, a, b, 8);
            let rho_plateau = mean_over(&field("density"), a, b, 8);
            let front = crossing(&pressure, 0.5 * exact.p, b, 2.0 * x_front);
            eprintln!(
                "{label}: plateau pressure {p_plateau:.5e} Pa (Hugoniot {:.5e}, rel. {:.1e}), density \
                 {rho_plateau:.3} (Hugoniot {:.3}); front at {front:.4e} m (exact {x_front:.4e} m, {:+.2} fine cells)",
                exact.p,
                (p_plateau - exact.p).abs() / exact.p,
                exact.rho,
                (front - x_front) / fine_dx
            );
            assert!(
                (rho_plateau - exact.rho).abs() < 1e-5 * exact.rho,
                "{label}: plateau density"
            );
            assert!(
                (p_plateau - exact.p).abs() < 5e-5 * exact.p,
                "{label}: plateau pressure"
            );
            assert!((front - x_front).abs() < fine_dx, "{label}: front position");
            for &i in &plateau {
                assert_eq!(normal[i].2, -pressure[i].2, "{label}: the liquid's normal stress");
            }
        } else {
            assert!(t_plateau < tm - 40.0);
            assert!(
                melted.iter().all(|&x| x < 10.0 * fine_dx),
                "{label}: only wall-heated cells melt: {melted:?}"
            );
        }
    }
}

/// Molten cells have no shear stiffness, in the waves as well as in the stress: in a
/// periodic bar of aluminium at its reference density and 4.48 GPa (1200 K by
/// [`ByHand`], above the melt temperature) a slab moving at 1 m/s splits into pulses
/// that travel at the liquid's bulk sound speed, and the bar holds no deviatoric
/// stress at all; at 0 Pa (298 K, solid) the same pulses travel at the longitudinal
/// speed and carry deviatoric stress. The speeds, by hand at `rho = rho0` (where
/// `p_H = e_H = 0`, `dp_H/drho = c0^2`, `de_H/drho = 0`): `c^2 = (dp/drho)_e + p /
/// rho^2 (dp/de)_rho = c0^2 + (1 + Gamma0) p / rho0`, 5815.4 m/s, and
/// `c_L^2 = c0^2 + 4 G / (3 rho0)`, 6497.9 m/s in the solid (the liquid's would be
/// 6856 m/s). The pulse's position is the first moment of the velocity right of the
/// slab, after 0.1 us; the speeds agree to 5e-4 (measured 1.2e-4 and 8e-5).
#[test]
fn molten_aluminium_carries_sound_at_the_bulk_speed() {
    let al = material("aluminum");
    let hand = ByHand::of(&al);
    let strength = al.strength.as_ref().expect("aluminium has strength");
    let Melt::Constant(tm) = strength.melt else {
        panic!("a constant melt temperature")
    };
    let g = constant_shear_modulus(strength);
    for (p, molten) in [(4.48e9, true), (0.0, false)] {
        let overrides = [
            format!("initial.background.pressure={p:e}"),
            format!("initial.regions.0.state.pressure={p:e}"),
        ];
        let out = run(LIQUID_DECK, &format!("solid-liquid-pulse-{p:e}"), &overrides);
        let rho0 = hand.rho0;
        let temperature = hand.temperature(rho0, p / (hand.gamma0 * rho0), 0.0);
        assert_eq!(temperature > tm, molten, "{temperature} K");
        let c2 = hand.c0 * hand.c0 + (1.0 + hand.gamma0) * p / rho0;
        let want = if molten { c2 } else { c2 + 4.0 * g / (3.0 * rho0) }.sqrt();
        let u = plot_field(&out, 0, "x_velocity");
        let stress = plot_field(&out, 0, "dev_stress_xx");
        let dx = out.levels[0].geom.dx()[0];
        let (centre, length) = (1.0e-3, 2.0e-3);
        let (mut m0, mut m1) = (0.0, 0.0);
        for (i, v) in u.iter().enumerate() {
            let x = (i as f64 + 0.5) * dx;
            if x > centre {
                m0 += v;
                m1 += v * x;
            }
        }
        let speed = (m1 / m0 - centre) / out.summary.final_time;
        let largest = stress.iter().fold(0.0f64, |a, s| a.max(s.abs()));
        eprintln!(
            "aluminium at {p:e} Pa ({temperature:.1} K): pulse speed {speed:.1} m/s, expected {want:.1} m/s \
             ({:+.1e}); largest |S_xx| {largest:e} Pa",
            speed / want - 1.0
        );
        assert!(m1 / m0 + 0.1e-3 < length, "the pulse stays in the bar");
        assert!((speed / want - 1.0).abs() < 5e-4, "pulse speed");
        assert_eq!(largest == 0.0, molten, "deviatoric stress");
    }
}

/// The Johnson-Cook flow stress of eq. (1), written out:
/// `(A + B eps^n)(1 + C ln(1 + rate / rate0))(1 - T*^m)`, `T* = (T - Tref)/(Tm - Tref)`
/// clamped to [0, 1].
fn johnson_cook(jc: &JohnsonCook, eps: f64, rate: f64, temperature: f64, tm: f64) -> f64 {
    let homologous = ((temperature - jc.reference_temperature) / (tm - jc.reference_temperature)).clamp(0.0, 1.0);
    (jc.a + jc.b * eps.powf(jc.n))
        * (1.0 + jc.c * (1.0 + rate / jc.reference_rate).ln())
        * (1.0 - homologous.powf(jc.m))
}

/// The constant shear modulus of a strength model.
fn constant_shear_modulus(strength: &Strength) -> f64 {
    let ShearModulus::Constant(g) = strength.shear_modulus else {
        panic!("a constant shear modulus")
    };
    g
}

/// Whether level-0 cell `q` of a two-level hierarchy touches a level-1 box (its state
/// then carries the reflux correction made after its step's plastic return).
fn next_to_fine(levels: &[Level], q: amr::IntVect) -> bool {
    let fine: Vec<amr::IndexBox> = levels[1].boxes().iter().map(|b| b.coarsen(2, 1)).collect();
    [-1, 1].iter().any(|&d| {
        let mut n = q;
        n[0] += d;
        fine.iter().any(|b| b.contains(n))
    })
}

/// Johnson-Cook hardening in a run: aluminium (aluminum.ron, A = 324 MPa, B = 114 MPa,
/// n = 0.42, C = 0.002, m = 1.34) driven at 400 m/s in uniaxial strain on two levels.
/// Every composite cell that yielded in the last Runge-Kutta stage (plastic strain
/// rate > 0; the finest cells and the coarse ones away from the fine level, whose
/// state is the corrector's own) has its von Mises stress on the flow stress
/// [`johnson_cook`] evaluated at its own plastic strain, plastic strain rate and
/// temperature, to 1e-12 relative. The temperature is the one the corrector saw: its
/// elastic athermal energy before the plastic work `Y d eps` left it, with
/// `d eps = rate * 2/3 dt` (the last stage's step, the deck's fixed step halved on the
/// fine level), computed by [`ByHand`]. The yielding cells span plastic strains from
/// 1e-9 (the precursor, relaxing through the rate term) to the plateau's 4.2 %, where
/// the hardening term `B eps^n` is 8 % of A; the flow stress without it misses by as
/// much, so the check sees the hardening. Independently of the flow stress, the
/// plateau's plastic strain is the uniaxial-strain kinematics'
/// `2/3 ln(rho/rho0) - S_vM / (3 G)` (the total equivalent strain less the elastic
/// part) to 1e-3. Measured: 215 yielding cells, worst relative deviation 2.0e-14;
/// without hardening at least 0.082 off; plateau strain 0.041640 against 0.041638.
#[test]
fn johnson_cook_hardening_sets_the_flow_stress_of_a_run() {
    let out = run(JC_DECK, "solid-jc-hardening", &[]);
    let solid = out.physics.solid().expect("a solid deck");
    let al = solid.material();
    let strength = al.strength.as_ref().expect("aluminium has strength");
    let YieldModel::JohnsonCook(jc) = &strength.yield_model else {
        panic!("aluminum.ron uses Johnson-Cook")
    };
    assert!(jc.b > 0.0 && jc.n > 0.0);
    let Melt::Constant(tm) = strength.melt else {
        panic!("a constant melt temperature")
    };
    let g = constant_shear_modulus(strength);
    let hand = ByHand::of(al);
    let dt = out.deck.time.fixed_dt.expect("the deck's fixed step");
    assert_eq!(out.levels.len(), 2, "two levels");
    let names = [
        "density",
        "x_velocity",
        "total_energy",
        "rho_plastic_energy",
        "rho_elastic_energy",
        "plastic_strain",
        "plastic_strain_rate",
        "von_mises",
    ];
    let fields: Vec<Vec<Vec<f64>>> = (0..2)
        .map(|l| names.iter().map(|n| plot_field(&out, l, n)).collect())
        .collect();
    let (mut worst, mut worst_without, mut count) = (0.0f64, f64::INFINITY, 0);
    let (mut worst_refluxed, mut refluxed_on_surface) = (f64::NEG_INFINITY, 0);
    let (mut eps_lo, mut eps_hi) = (f64::INFINITY, 0.0f64);
    for (l, q) in composite_cells(&out.levels) {
        let skip = l == 0 && next_to_fine(&out.levels, q);
        let k = out.levels[l].geom.domain.offset(q);
        let v: Vec<f64> = fields[l].iter().map(|f| f[k]).collect();
        let &[rho, u, total, rho_pl, rho_el, eps, rate, von_mises] = &v[..] else {
            unreachable!()
        };
        if rate <= 0.0 {
            continue;
        }
        let increment = rate * (2.0 / 3.0) * dt / f64::from(1 << l);
        let e = total / rho - 0.5 * u * u;
        let athermal = (rho_pl + rho_el + von_mises * increment) / rho;
        let temperature = hand.temperature(rho, e, athermal);
        let flow = johnson_cook(jc, eps, rate, temperature, tm);
        if skip {
            // Refluxed after the last stage, then returned again over the step's dt if
            // the correction took it past the yield surface (and left alone inside it).
            let increment = rate * dt;
            let athermal = (rho_pl + rho_el + von_mises * increment) / rho;
            let flow = johnson_cook(jc, eps, rate, hand.temperature(rho, e, athermal), tm);
            let excess = (von_mises - flow) / flow;
            worst_refluxed = worst_refluxed.max(excess);
            refluxed_on_surface += usize::from(excess.abs() < 1e-12);
            continue;
        }
        worst = worst.max((von_mises - flow).abs() / flow);
        if eps > 0.03 {
            let without = JohnsonCook { b: 0.0, ..jc.clone() };
            let soft = johnson_cook(&without, eps, rate, temperature, tm);
            worst_without = worst_without.min((von_mises - soft).abs() / flow);
        }
        count += 1;
        eps_lo = eps_lo.min(eps);
        eps_hi = eps_hi.max(eps);
    }
    eprintln!(
        "JC aluminium: {count} yielding cells, plastic strain {eps_lo:.2e} to {eps_hi:.4e}: von Mises vs flow stress \
         worst {worst:.2e}; flow stress without hardening misses by at least {worst_without:.3} (eps > 0.03)"
    );
    assert!(count > 150, "too few yielding cells");
    assert!(
        eps_lo < 1e-6 && eps_hi > 0.04,
        "the yielding cells span the hardening curve"
    );
    assert!(jc.b * eps_hi.powf(jc.n) > 0.07 * jc.a);
    assert!(worst < 1e-12, "von Mises off the Johnson-Cook flow stress by {worst:e}");
    eprintln!(
        "JC aluminium: refluxed yielding cells: {refluxed_on_surface} on the flow stress, the largest von Mises \
         stress over it {worst_refluxed:.2e}"
    );
    assert!(
        worst_refluxed < 1e-12,
        "a refluxed cell is {worst_refluxed:e} outside the yield surface"
    );
    assert!(worst_without > 0.05, "the check must see the hardening term");

    // Plateau kinematics: the plastic strain is the total equivalent strain less the
    // elastic one. Where the plateau is: the hydrodynamic shock's `Us - up` (the
    // plastic front's speed to a few per cent) puts the front at x_pl.
    let x_pl = (hand.shock(400.0).us - 400.0) * out.summary.final_time;
    let (a, b) = (0.25 * x_pl, 0.75 * x_pl);
    let mean = |name: &str| mean_over(&composite_field_1d(&out, name), a, b, 8);
    let (rho, von_mises, eps) = (mean("density"), mean("von_mises"), mean("plastic_strain"));
    let want = 2.0 / 3.0 * (rho / hand.rho0).ln() - von_mises / (3.0 * g);
    eprintln!("JC aluminium: plateau plastic strain {eps:.6} (kinematics {want:.6})");
    assert!((eps - want).abs() < 1e-3 * want, "plateau plastic strain");
}

/// The temperature behind an elastic-plastic shock: the paper's aluminium EOS and
/// caloric model, perfectly plastic (Y = 0.3 GPa, G = 27.6 GPa), driven at 400 m/s on
/// two levels. The exact precursor and plastic states come from the jump conditions
/// ([`PistonSolution`]); their temperatures from [`ByHand`]: the isentrope's
/// `T0 (rho/rho0)^Gamma0` plus the heat `e - e_s(rho) - e_el`, where the elastic
/// athermal energy is what the hypo-elastic path stores up to the elastic limit,
/// `e_el = 4/3 G/rho0 [1 - (1 + L) e^-L]` with `L = Y / (2G)` (`rho de_el = -S_xx
/// dln(rho)`, `S_xx = -4/3 G ln(rho/rho0)`), and keeps through perfectly plastic flow
/// (`S : D = Y d eps` there); the plastic work is heat (Taylor-Quinney 1). Expected:
/// precursor 301.2442 K (isentrope 301.2404 K; e_el 194.44 J/kg, 0.217 K), plastic
/// plateau 351.2731 K (isentrope 341.7622 K: 9.51 K of shock and plastic-work heat).
/// The plateau means (middle halves of the plateaus) agree to 0.002 K and 0.05 K;
/// measured -0.0001 K and -0.028 K (of which -0.010 K is the numerical shock's 4.7 %
/// extra elastic athermal energy, 203.7 J/kg, the rest its energy error of 2e-4).
/// The precursor's elastic athermal energy is the path's to 1e-3 (measured 3e-4).
#[test]
fn the_temperature_behind_an_elastic_plastic_shock_follows_the_energy_partition() {
    let piston = 400.0;
    let out = run(TEMPERATURE_DECK, "solid-temperature", &[]);
    assert_eq!(out.levels.len(), 2, "two levels");
    let al = out.physics.solid().expect("a solid deck").material();
    let strength = al.strength.as_ref().expect("strength");
    let YieldModel::PerfectlyPlastic(y) = strength.yield_model else {
        panic!("a perfectly plastic deck")
    };
    let g = constant_shear_modulus(strength);
    let hand = ByHand::of(al);
    let exact = PistonSolution::new(al, piston);
    let strain = y / (2.0 * g);
    let e_el = 4.0 / 3.0 * g / hand.rho0 * (1.0 - (1.0 + strain) * (-strain).exp());
    let time = out.summary.final_time;
    let x_pre = (exact.precursor.speed - piston) * time;
    let x_pl = (exact.plastic.speed - piston) * time;
    let temperature = composite_field_1d(&out, "temperature");
    let elastic: Profile = composite_field_1d(&out, "rho_elastic_energy");
    let density = composite_field_1d(&out, "density");
    for (wave, state, (a, b), tolerance) in [
        (
            "precursor",
            &exact.precursor.behind,
            (x_pl + 0.25 * (x_pre - x_pl), x_pl + 0.75 * (x_pre - x_pl)),
            0.002,
        ),
        ("plastic", &exact.plastic.behind, (0.25 * x_pl, 0.75 * x_pl), 0.05),
    ] {
        let want = hand.temperature(state.rho, state.e, e_el);
        let isentrope = hand.temperature(state.rho, hand.isentrope_energy(state.rho), 0.0);
        let measured = mean_over(&temperature, a, b, 8);
        let stored = mean_over(&elastic, a, b, 8) / mean_over(&density, a, b, 8);
        eprintln!(
            "temperature behind the {wave} wave: {measured:.4} K, expected {want:.4} K ({:+.4} K); isentrope \
             {isentrope:.4} K, elastic energy {stored:.2} J/kg (path {e_el:.2} J/kg, {:.4} K)",
            measured - want,
            e_el / hand.cv
        );
        assert!((measured - want).abs() < tolerance, "{wave}: temperature");
        if wave == "precursor" {
            assert!((stored - e_el).abs() < 1e-3 * e_el, "precursor elastic energy");
        }
    }
}
