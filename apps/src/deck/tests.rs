//! Loading the verification decks, their round trip, and refusals by field.

use super::{load_deck, parse_deck, DeckError, InitialDeck, WaveProfile};
use std::path::{Path, PathBuf};

fn verification_deck(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../inputs/verification")
        .join(name)
}

/// The smooth-problem decks load, their resolved text (what outputs and checkpoints
/// record) loads back to the same deck, and a deck written before `profile` and
/// `wave_numbers` existed still means the sine wave along its axis.
#[test]
fn smooth_problem_decks_load_and_round_trip() {
    for name in ["entropy_wave.ron", "henrick_advection.ron", "isentropic_vortex.ron"] {
        let path = verification_deck(name);
        let (deck, resolved) = load_deck(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        let (again, _) = parse_deck(&resolved, &path, &[]).unwrap_or_else(|e| panic!("{e}\n{resolved}"));
        assert_eq!(again, deck, "{name}");
    }
    let (deck, _) = load_deck(&verification_deck("entropy_wave.ron"), &[]).unwrap();
    assert!(matches!(
        deck.initial,
        InitialDeck::EntropyWave {
            axis: Some(0),
            wave_numbers: None,
            profile: WaveProfile::Sine,
            ..
        }
    ));
}

/// Each smooth problem refuses, by field, the settings it cannot set up.
#[test]
fn smooth_problems_refuse_what_they_cannot_set_up() {
    let cases = [
        (
            "isentropic_vortex.ron",
            "strength: 5.0",
            "strength: 20.0",
            "initial.strength",
        ),
        (
            "isentropic_vortex.ron",
            "center: [5.0, 5.0]",
            "center: [5.0]",
            "initial.center",
        ),
        (
            "isentropic_vortex.ron",
            "(gamma: 1.4)",
            "(gamma: 1.4, p_inf: 0.5)",
            "initial.base.material",
        ),
        (
            "henrick_advection.ron",
            "wave_numbers: [1, 1]",
            "wave_numbers: [0, 0]",
            "initial.wave_numbers",
        ),
        (
            "henrick_advection.ron",
            "wave_numbers: [1, 1]",
            "wave_numbers: [1, 1], axis: 0",
            "initial",
        ),
        ("henrick_advection.ron", "wave_numbers: [1, 1],", "", "initial"),
        ("entropy_wave.ron", "axis: 0", "axis: 1", "initial.axis"),
    ];
    for (name, from, to, want) in cases {
        let path = verification_deck(name);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{name} has no `{from}`");
        match parse_deck(&text.replace(from, to), &path, &[]) {
            Err(DeckError::Invalid { field, .. }) => assert_eq!(field, want, "{name}: `{to}`"),
            other => panic!("{name} with `{to}`: expected a refusal of {want}, got {other:?}"),
        }
    }
}

/// Every deck in `inputs/` (examples, verification, bench) loads: shapes written before
/// images and Booleans existed keep their meaning.
#[test]
fn every_deck_in_inputs_loads() {
    let inputs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../inputs");
    let mut count = 0;
    for folder in ["examples", "verification", "bench"] {
        for entry in std::fs::read_dir(inputs.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "ron") {
                load_deck(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
                count += 1;
            }
        }
    }
    assert!(count > 20, "{count} decks");
}

/// The thermal-explosion deck loads and round-trips; its start is a temperature (also
/// from the command line), the reaction switch and the deck's specific heat reach the
/// built module, and `reaction: ()` takes the default threshold.
#[test]
fn reacting_solid_deck_loads_with_a_temperature_and_round_trips() {
    use crate::modules;
    use physics::materials::thermal::SpecificHeat;
    let path = verification_deck("thermal_explosion.ron");
    let overrides = ["initial.background.temperature=1100".to_string()];
    let (deck, resolved) = load_deck(&path, &overrides).unwrap_or_else(|e| panic!("{e}"));
    let (again, _) = parse_deck(&resolved, &path, &[]).unwrap_or_else(|e| panic!("{e}\n{resolved}"));
    assert_eq!(again, deck);
    let InitialDeck::Regions { background, .. } = &deck.initial else {
        panic!("a Regions deck");
    };
    assert_eq!((background.pressure, background.temperature), (None, Some(1100.0)));
    let built = modules::of(&deck.physics).build(1);
    let solid = built.solid().expect("a solid");
    assert_eq!(solid.layout().nspecies, 4);
    assert_eq!(solid.material().thermal.specific_heat, SpecificHeat::Constant(2359.0));
    // The state starts at the temperature asked for.
    let p = built.pressure_at_temperature("hmx_epp", 1900.0, 1100.0).unwrap();
    let u = built.converter("hmx_epp")(&physics::euler::Primitive {
        rho: 1900.0,
        velocity: [0.0; 3],
        p,
    });
    let e = u[solid.layout().energy] / 1900.0;
    let t = solid.material().temperature(1900.0, e, 0.0);
    assert!((t - 1100.0).abs() < 1e-9, "starts at {t} K");
    assert_eq!(u[solid.layout().species], 1900.0, "all HMX");

    let text = std::fs::read_to_string(&path).unwrap();
    let short = text.replace("reaction: (threshold_temperature: 400.0)", "reaction: ()");
    let (deck, _) = parse_deck(&short, &path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let built = modules::of(&deck.physics).build(1);
    let chemistry = built.solid().unwrap().chemistry().expect("reacting");
    assert_eq!(
        chemistry.options.threshold_temperature,
        physics::solid::reaction::DEFAULT_THRESHOLD_TEMPERATURE
    );
    // Without `reaction` the module is inert and has no species.
    let inert = text.replace("reaction: (threshold_temperature: 400.0),", "");
    let (deck, resolved) = parse_deck(&inert, &path, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(!resolved.contains("reaction: (threshold"), "{resolved}");
    let built = modules::of(&deck.physics).build(1);
    assert!(built.solid().unwrap().chemistry().is_none());
    assert_eq!(built.solid().unwrap().layout().nspecies, 0);
}

/// States give exactly one of pressure and temperature, a reacting solid needs a
/// material with kinetics, and the Euler gases take no temperature: refused by field.
#[test]
fn temperature_and_reaction_settings_are_refused_by_field() {
    let explosion = "thermal_explosion.ron";
    let cases = [
        (
            explosion,
            "temperature: 1000.0",
            "temperature: 1000.0, pressure: 1e5",
            "initial.background.temperature",
        ),
        (explosion, "temperature: 1000.0", "", "initial.background.pressure"),
        (
            explosion,
            "temperature: 1000.0",
            "temperature: -5.0",
            "initial.background.temperature",
        ),
        (
            explosion,
            "threshold_temperature: 400.0",
            "threshold_temperature: -1.0",
            "physics.reaction.threshold_temperature",
        ),
        (
            explosion,
            "specific_heat: Constant(2359.0)",
            "specific_heat: Constant(-1.0)",
            "physics.specific_heat.Constant",
        ),
        (
            "copper_piston.ron",
            "material: \"copper\")",
            "material: \"copper\", reaction: ())",
            "physics.reaction",
        ),
        (
            "sod.ron",
            "velocity: [0.0], pressure: 1.0)",
            "velocity: [0.0], temperature: 300.0)",
            "initial.background.temperature",
        ),
    ];
    for (name, from, to, want) in cases {
        let path = verification_deck(name);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{name} has no `{from}`");
        match parse_deck(&text.replace(from, to), &path, &[]) {
            Err(DeckError::Invalid { field, reason, .. }) => {
                assert_eq!(field, want, "{name}: `{to}`: {reason}")
            }
            other => panic!("{name} with `{to}`: expected a refusal of {want}, got {other:?}"),
        }
    }
}

/// Void, the shock-pulse boundary and the multi-material module's sections refused by
/// field where they do not apply or do not make sense.
#[test]
fn void_pulse_and_multi_material_settings_are_refused_by_field() {
    let cases = [
        (
            "sod.ron",
            r#"state: (material: "gas""#,
            r#"state: (material: "void""#,
            "initial.regions.0.state.material",
        ),
        (
            "shock_pulse_1d.ron",
            "duration: 5e-9",
            "duration: 0.0",
            "boundaries.x.lo.duration",
        ),
        (
            "shock_pulse_1d.ron",
            "hold: 2e-9",
            "hold: -1e-9",
            "boundaries.x.lo.hold",
        ),
        (
            "interface_gas_gas.ron",
            "lo: Outflow, hi: Outflow",
            r#"lo: Inflow([(time: 0.0, state: (material: "left", density: 1.0, velocity: [0.0], pressure: 1e5))]), hi: Outflow"#,
            "boundaries.x.lo",
        ),
        (
            "interface_gas_gas.ron",
            r#"(name: "right""#,
            r#"(name: "left""#,
            "physics.materials.1.name",
        ),
        (
            "interface_gas_gas.ron",
            r#"(name: "right""#,
            r#"(name: "void""#,
            "physics.materials.1.name",
        ),
        (
            "interface_gas_gas.ron",
            "Gas(gamma: 1.2)",
            "Gas(gamma: 1.0)",
            "physics.materials.1.model.gamma",
        ),
        (
            "interface_gas_gas.ron",
            "pressure: 1e4",
            "temperature: 300.0",
            "initial.regions.0.state.temperature",
        ),
    ];
    for (name, from, to, want) in cases {
        let path = verification_deck(name);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{name} has no `{from}`");
        match parse_deck(&text.replacen(from, to, 1), &path, &[]) {
            Err(DeckError::Invalid { field, reason, .. }) => assert_eq!(field, want, "{name}: `{to}`: {reason}"),
            other => panic!("{name} with `{to}`: expected a refusal of {want}, got {other:?}"),
        }
    }
}
