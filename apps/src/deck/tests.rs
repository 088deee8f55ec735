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
