//! The paper's case decks (`inputs/paper/`, issue #16) run in CI at their reduced size
//! for a few steps, so that none of them rots: every deck there loads, builds its
//! materials and image geometry, and steps with every cell physical.

use verification::harness::{input, run};

#[test]
fn every_paper_deck_runs_its_first_steps() {
    let mut decks: Vec<String> = std::fs::read_dir(input("paper"))
        .unwrap()
        .filter_map(|e| {
            let name = e.ok()?.file_name().to_string_lossy().into_owned();
            name.ends_with(".ron").then_some(name)
        })
        .collect();
    decks.sort();
    assert!(decks.len() >= 2, "the paper's decks are missing: {decks:?}");
    for deck in &decks {
        let out = run(
            &format!("paper/{deck}"),
            &format!("paper-{deck}"),
            &["time.max_steps=3".into()],
        );
        eprintln!("{deck}: {} steps to {:e} s", out.summary.steps, out.summary.final_time);
        assert_eq!(out.summary.steps, 3, "{deck}");
    }
}
