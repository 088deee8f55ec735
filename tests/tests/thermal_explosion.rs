//! Constant-volume adiabatic thermal explosion of HMX (issue #15): the solid module with
//! Tarver's chemistry (`inputs/verification/thermal_explosion.ron`: uniform HMX at
//! rest, periodic, constant Cv = 2359 J/(kg K)) against an independent explicit
//! Dormand-Prince integration of the same rates ([`verification::thermal_explosion`]),
//! from 1000, 1100 and 1200 K:
//!
//! - the time at which the temperature passes 2000 K within 1 % of the reference;
//! - the total energy, `total_energy` plus the chemical energy `sum_j h_j rho Y_j`
//!   (species enthalpies from the heats of reaction, written out here), conserved to
//!   round-off (a few ulps a step) at every step;
//! - the final temperature: the energy balance `Cv (T - T0) = -sum_j h_j Y_j` of the
//!   species left, and, from 1000 K after 4 us (Y_final > 0.9999), the temperature of
//!   complete reaction `T0 + 1400 cal/g / Cv` within the heat the last intermediate
//!   gases still hold.
//!
//! The run's temperature comes from its integrals after every step (uniform cells):
//! specific energy and athermal energies per mass, through the material's caloric EOS.
//! The step is fixed at 1/1000 of the reference ignition time, so the crossing,
//! interpolated linearly between steps, is sampled to 0.1 %.

use physics::materials::reaction::TarverKinetics;
use physics::materials::thermal::SpecificHeat;
use verification::harness::{component, run};
use verification::thermal_explosion::{Explosion, Step};

const DECK: &str = "verification/thermal_explosion.ron";
const IGNITION: f64 = 2000.0;

/// The reference model of a material's kinetics and a constant specific heat.
fn reference(kinetics: &TarverKinetics, cv: f64) -> Explosion {
    let step = |s: &physics::materials::reaction::ArrheniusStep| Step {
        ln_z: s.ln_z,
        activation_kcal_per_mol: s.activation_energy_kcal_per_mol,
        heat_cal_per_g: s.heat_cal_per_g,
    };
    Explosion {
        steps: [step(&kinetics.a_to_b), step(&kinetics.b_to_c), step(&kinetics.c_to_d)],
        cv,
    }
}

/// What one run gave.
struct Measured {
    t0: f64,
    crossing: f64,
    reference: f64,
    /// Largest |total energy - initial| over the steps, relative to the heat of complete
    /// reaction of the domain's mass.
    energy_drift: f64,
    final_temperature: f64,
    final_fractions: [f64; 4],
    model: Explosion,
    steps: usize,
}

/// Runs the deck from `t0` K with the step `ignition / 1000` of the reference's
/// ignition time, to `final_factor` times that time (or `final_time` if given).
fn explode(t0: f64, final_time: Option<f64>, name: &str) -> Measured {
    // The kinetics and specific heat the deck runs with, from a run of one step.
    let probe = run(DECK, &format!("{name}_probe"), &["time.max_steps=1".into()]);
    let solid = probe.physics.solid().expect("a solid deck");
    let kinetics = solid.material().reaction.clone().expect("HMX has kinetics");
    let SpecificHeat::Constant(cv) = solid.material().thermal.specific_heat else {
        panic!("the deck's specific heat is constant");
    };
    let model = reference(&kinetics, cv);
    let reference = model.time_to(t0, IGNITION, 1e-11).time;
    let dt = reference / 1000.0;
    let final_time = final_time.unwrap_or(2.0 * reference);
    let ran = run(
        DECK,
        name,
        &[
            format!("initial.background.temperature={t0}"),
            format!("time.fixed_dt={dt:e}"),
            format!("time.final_time={final_time:e}"),
        ],
    );
    let solid = ran.physics.solid().expect("a solid deck");
    let layout = *solid.layout();
    assert_eq!(layout.nspecies, 4, "the reacting state carries four species");
    let rho = component(ran.level(), 0)[0];
    let h = model.enthalpies();
    // Specific values (integral over the mass) after each step.
    let specific = |n: usize, c: usize| ran.integrals[n][c] / ran.integrals[n][0];
    let temperature = |n: usize| {
        let athermal = specific(n, layout.plastic_energy) + specific(n, layout.elastic_energy);
        solid.material().temperature(rho, specific(n, layout.energy), athermal)
    };
    let total = |n: usize| {
        ran.integrals[n][layout.energy] + (0..4).map(|j| h[j] * ran.integrals[n][layout.species + j]).sum::<f64>()
    };
    let steps = ran.integrals.len() - 1;
    let time = |n: usize| (n as f64 * dt).min(final_time);
    let first_hot = (0..=steps)
        .find(|&n| temperature(n) >= IGNITION)
        .unwrap_or_else(|| panic!("T0 = {t0}: the run never passes {IGNITION} K"));
    assert!(first_hot > 0, "T0 = {t0}: the start is already above {IGNITION} K");
    let (ta, tb) = (temperature(first_hot - 1), temperature(first_hot));
    let crossing = time(first_hot - 1) + (IGNITION - ta) / (tb - ta) * (time(first_hot) - time(first_hot - 1));
    let heat_scale = ran.integrals[0][0] * h[3].abs();
    let energy_drift = (0..=steps)
        .map(|n| (total(n) - total(0)).abs() / heat_scale)
        .fold(0.0, f64::max);
    let mass = ran.integrals[steps][0];
    let final_fractions = std::array::from_fn(|j| ran.integrals[steps][layout.species + j] / mass);
    Measured {
        t0: temperature(0),
        crossing,
        reference,
        energy_drift,
        final_temperature: temperature(steps),
        final_fractions,
        model,
        steps,
    }
}

/// Checks one run and prints its figures.
fn check(m: &Measured) {
    let error = (m.crossing - m.reference) / m.reference;
    eprintln!(
        "T0 = {:.6} K: T passes {IGNITION} K at {:.6e} s, reference {:.6e} s, relative error {error:+.3e}; \
         {} steps; energy drift {:.2e} of the heat of reaction; final T {:.4} K, Y = {:?}",
        m.t0, m.crossing, m.reference, m.steps, m.energy_drift, m.final_temperature, m.final_fractions
    );
    assert!(error.abs() < 0.01, "T0 = {}: ignition time off by {error:e}", m.t0);
    // Round-off: each step adds the released heat to `total_energy` (2.4 times the
    // heat of reaction) and rewrites the partial densities, a few ulps a step, which
    // accumulate over the steps (measured 1e-13 after 2000 steps, 4e-12 after 46522).
    let round_off = 5e-16 * m.steps.max(1000) as f64;
    assert!(
        m.energy_drift < round_off,
        "T0 = {}: total energy drifts by {:e} of the heat of reaction (round-off bound {round_off:e})",
        m.t0,
        m.energy_drift
    );
    // Energy balance with the constant Cv: the heat the species released.
    let h = m.model.enthalpies();
    let released = -(0..4).map(|j| h[j] * m.final_fractions[j]).sum::<f64>();
    let balance = m.t0 + released / m.model.cv;
    assert!(
        (m.final_temperature - balance).abs() < 1e-9 * balance,
        "T0 = {}: final T {} vs the energy balance {balance}",
        m.t0,
        m.final_temperature
    );
    let sum: f64 = m.final_fractions.iter().sum();
    assert!((sum - 1.0).abs() < 1e-12, "mass fractions sum to {sum}");
}

#[test]
fn ignition_times_match_an_independent_integration() {
    for (t0, name) in [(1000.0, "te_1000"), (1100.0, "te_1100"), (1200.0, "te_1200")] {
        check(&explode(t0, None, name));
    }
}

/// From 1000 K to 4 us: essentially complete reaction, at the temperature the total
/// heat of reaction gives.
#[test]
fn complete_reaction_reaches_the_temperature_of_the_heat_of_reaction() {
    let m = explode(1000.0, Some(4e-6), "te_full");
    check(&m);
    let full = m.model.complete_reaction_temperature(m.t0);
    // What the intermediate gases left still hold: Y_C (h_C - h_D) / Cv (A, B are gone).
    let h = m.model.enthalpies();
    let held = m.final_fractions[2] * (h[2] - h[3]) / m.model.cv;
    eprintln!(
        "complete reaction: T = {:.4} K, T0 + Q / Cv = {full:.4} K, held by Y_C: {held:.4} K",
        m.final_temperature
    );
    assert!(m.final_fractions[3] > 0.9999, "Y_final = {}", m.final_fractions[3]);
    assert!(
        (full - m.final_temperature - held).abs() < 1e-6 * full,
        "T = {} vs {full} - {held}",
        m.final_temperature
    );
    assert!((full - m.final_temperature).abs() < 0.5);
}

/// The same to 100 us: Y_C below 1e-5 (second-order tail of 2C -> D).
#[test]
#[ignore = "46522 steps (about 1 s in release); run with --ignored"]
fn complete_reaction_long() {
    let m = explode(1000.0, Some(1e-4), "te_long");
    check(&m);
    let full = m.model.complete_reaction_temperature(m.t0);
    eprintln!("long: T = {:.6} K vs {full:.6} K", m.final_temperature);
    assert!((full - m.final_temperature).abs() < 0.02);
}

/// HMX as a reacting material of the multi-material module (its one material, with the
/// `Solid` module's `reaction` and `specific_heat` switches) explodes as the solid
/// module's HMX does: temperature and mass fractions after 2.5 us from 1000 K (past
/// ignition, about 2 us) within 1e-9 relative.
#[test]
fn hmx_in_the_multi_material_module_explodes_as_in_the_solid_module() {
    let overrides = ["time.final_time=2.5e-6".to_string()];
    let solid = run(DECK, "explosion-solid", &overrides);
    let text = std::fs::read_to_string(verification::harness::input(DECK))
        .unwrap()
        .replace(
            r#"physics: Solid(
        material: "hmx_epp",
        reaction: (threshold_temperature: 400.0),
        specific_heat: Constant(2359.0), // J/(kg K), paper SI 2.1 (as hmx_epp.ron)
    ),"#,
            r#"physics: MultiMaterial(materials: [(name: "hmx_epp", model: Solid(
        material: "hmx_epp",
        reaction: (threshold_temperature: 400.0),
        specific_heat: Constant(2359.0),
    ))]),
    time: (final_time: 2.5e-6, fixed_dt: 2.0e-9),"#,
        )
        .replace("    time: (final_time: 4.0e-6, fixed_dt: 2.0e-9),\n", "");
    assert!(
        text.contains("MultiMaterial") && !text.contains("4.0e-6"),
        "the deck was not rewritten"
    );
    let multi = verification::harness::run_text("explosion-multi", &text);
    assert!(multi.physics.module().plot_fields().contains(&"material".to_string()));
    assert_eq!(multi.summary.steps, solid.summary.steps);
    let mut worst: f64 = 0.0;
    for field in ["temperature", "Y_hmx", "Y_fragments", "Y_intermediate", "Y_final"] {
        let (a, b) = (
            verification::harness::plot_field(&solid, 0, field),
            verification::harness::plot_field(&multi, 0, field),
        );
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x - y).abs() / x.abs().max(1e-3));
        }
    }
    let t = verification::harness::plot_field(&multi, 0, "temperature")[0];
    eprintln!("multi-material HMX at 2.5 us: {t:.1} K, largest relative difference from the solid module {worst:.2e}");
    assert!(t > 2000.0, "it has not ignited ({t} K)");
    assert!(worst < 1e-9);
}

/// Hot HMX (1000 K) beside cold Estane in the multi-material module: the HMX reacts
/// (its cells pass 2000 K and carry final products) while the binder beside it, whose
/// cells hold HMX's ghost values as the HMX copy sees them, takes no chemistry; every
/// cell stays physical through ignition.
#[test]
fn reacting_hmx_beside_a_binder_reacts_only_where_it_is() {
    let text = r#"(
    geometry: (cells: [40], prob_lo: [0.0], prob_hi: [4.0e-3]),
    boundaries: (x: (lo: Reflecting, hi: Reflecting)),
    amr: (max_grid_size: 40, blocking_factor: 4),
    time: (final_time: 2.5e-6, cfl: 0.5),
    physics: MultiMaterial(materials: [
        (name: "binder", model: Solid(material: "estane")),
        (name: "hmx", model: Solid(material: "hmx_epp", reaction: (), specific_heat: Constant(2359.0))),
    ]),
    initial: Regions(
        background: (material: "binder", density: 1190.0, velocity: [0.0], pressure: 0.0),
        regions: [(shape: Box(lo: [2.0e-3], hi: [5.0e-3]),
                   state: (material: "hmx", density: 1900.0, velocity: [0.0], temperature: 1000.0))],
    ),
    output: (plot_initial: false),
)"#;
    let out = verification::harness::run_text("explosion-beside-binder", text);
    let field = |name: &str| verification::harness::plot_field(&out, 0, name);
    let (material, temperature, y_final) = (field("material"), field("temperature"), field("Y_final"));
    let hmx: Vec<usize> = (0..material.len()).filter(|&i| material[i] == 1.0).collect();
    let binder: Vec<usize> = (0..material.len()).filter(|&i| material[i] == 0.0).collect();
    let hottest_binder = binder.iter().map(|&i| temperature[i]).fold(0.0, f64::max);
    let coolest_hmx = hmx.iter().map(|&i| temperature[i]).fold(f64::INFINITY, f64::min);
    eprintln!(
        "HMX beside binder at 2.5 us: HMX {} cells, coolest {coolest_hmx:.0} K; binder {} cells, hottest {hottest_binder:.0} K",
        hmx.len(),
        binder.len()
    );
    assert!(!hmx.is_empty() && !binder.is_empty());
    assert!(hmx.iter().all(|&i| y_final[i] > 0.5), "the HMX has not burnt");
    assert!(binder.iter().all(|&i| y_final[i] == 0.0), "species in the binder");
    assert!(coolest_hmx > 2000.0);
}
