//! `amr chart` (columns of CSV files as curves on one PNG) and the paper's case-matrix
//! script `tools/paper_cases.sh`, which runs the sec. 3.1 and 3.3 decks and draws their
//! comparison figures with it. The script runs here with two steps per deck, so that it
//! cannot rot; its full run is in the #16 note.

mod support;

use std::path::Path;
use std::process::Command;
use support::{amr, read_png, scratch, stderr};

/// Pixels of `colour` in an RGB buffer.
fn count(pixels: &[u8], colour: [u8; 3]) -> usize {
    pixels.chunks(3).filter(|p| *p == colour).count()
}

#[test]
fn two_csv_files_give_two_curves() {
    let dir = scratch("chart");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    std::fs::write(
        &a,
        "time,temperature,emissivity\n0,300,1\n1e-9,5000,0.1\n2e-9,900,0.5\n",
    )
    .unwrap();
    std::fs::write(&b, "time,temperature,emissivity\n0,300,1\n1e-9,,0.1\n2e-9,1200,0.5\n").unwrap();
    let png = dir.join("cases.png");
    let out = amr(&[
        "chart",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--x",
        "time",
        "--y",
        "temperature",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (w, h, pixels) = read_png(&png);
    assert_eq!((w, h), (640, 480));
    for colour in &apps::curves::COLOURS[..2] {
        assert!(count(&pixels, *colour) > 200, "{colour:?}");
    }
    assert_eq!(count(&pixels, apps::curves::COLOURS[2]), 0);

    // A column that is not there, and labels that do not match the files.
    let out = amr(&[
        "chart",
        a.to_str().unwrap(),
        "--x",
        "time",
        "--y",
        "T",
        "-o",
        png.to_str().unwrap(),
    ]);
    let message = stderr(&out);
    assert!(!out.status.success());
    assert!(message.contains("a.csv") && message.contains("`T`"), "{message}");
    let out = amr(&[
        "chart",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--x",
        "time",
        "--y",
        "temperature",
        "--label",
        "one",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(stderr(&out).contains("1 --label for 2 CSV files"), "{}", stderr(&out));
}

/// The rows of a CSV file after its header, split at commas.
fn rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn the_paper_case_script_runs_the_matrix_and_draws_its_figures() {
    let dir = scratch("paper-cases");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tools/paper_cases.sh");
    let out = Command::new("bash")
        .arg(&script)
        .args(["--out", dir.to_str().unwrap(), "time.max_steps=2"])
        .env("AMR", env!("CARGO_BIN_EXE_amr"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        stderr(&out)
    );
    // Sec. 3.1: the centreline of A spans its 150 um, B's its 120 um, at each time.
    for ns in [3, 5, 9, 14, 26] {
        for (setup, height) in [("A", 150e-6), ("B", 120e-6)] {
            let line = rows(&dir.join(format!("{setup}_{ns}ns.csv")));
            let top: f64 = line.last().unwrap()[0].parse().unwrap();
            assert!((top - height).abs() < 2e-6, "{setup} at {ns} ns ends at {top}");
            assert!(line.iter().all(|r| r[1].parse::<f64>().unwrap().is_finite()));
        }
        assert_eq!(read_png(&dir.join(format!("centreline_{ns}ns.png"))).0, 640);
    }
    // Sec. 3.3: a pyrometry row per plotfile of each case, and the peaks table.
    for n in 1..=3 {
        assert!(rows(&dir.join(format!("case{n}_pyrometry.csv"))).len() >= 2);
    }
    for figure in ["pyrometry_cases.png", "peak_cases.png"] {
        assert_eq!(read_png(&dir.join(figure)).0, 640);
    }
    let peaks = rows(&dir.join("pyrometry_peaks.csv"));
    let paper: Vec<&str> = peaks.iter().map(|r| r[3].as_str()).collect();
    assert_eq!(paper, ["8300", "7900", "6600"]);
    // Two steps heat nothing yet: every case's crystal is at its initial 298 K.
    for row in &peaks {
        let t: f64 = row[2].parse().unwrap();
        assert!((t - 298.0).abs() < 1.0, "{row:?}");
    }
}
