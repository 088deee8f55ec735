//! `amr lineout` over a series of plotfiles: known linear profiles at three times (one
//! of them two-level) give exactly the expected CSV at the cell centres of the finest
//! grid, with the times in the header; `--plot` writes a PNG with one curve colour per
//! plotfile; plotfiles of different domains are refused, naming them. `amr plot` over
//! several plotfiles writes numbered frames.

mod support;

use amr::geometry::{Geometry, IndexBox};
use std::path::{Path, PathBuf};
use support::{amr, read_png, scratch, stderr, write};

/// Centre of cell `i` of width `dx` from 0.
fn centre(i: i64, dx: f64) -> f64 {
    (i as f64 + 0.5) * dx
}

/// The profiles on [0, 2] x [0, 1]: at t = 0.1 p = 1 + 2x on 8 x 4 cells; at t = 0.2
/// p = 3 - x on 8 x 4 cells with a level 1 patch (16 x 8 grid) over fine cells
/// i = 4..11, j = 2..5 (x in [0.5, 1.5), holding the centre line y = 0.5); at t = 0.3
/// p = 5 + x / 2 on 4 x 2 cells. Returns the paths.
fn three_plotfiles(dir: &Path) -> Vec<PathBuf> {
    let paths: Vec<PathBuf> = (0..3).map(|n| dir.join(format!("plt{n}"))).collect();
    let g8 = Geometry::new(2, [8, 4, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let g4 = Geometry::new(2, [4, 2, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let rising = |c: usize, i: i64, _: i64| if c == 0 { 1.0 } else { 1.0 + 2.0 * centre(i, 0.25) };
    write(
        &paths[0],
        0.1,
        &["density", "pressure"],
        &[(g8.clone(), vec![IndexBox::new([0, 0, 0], [7, 3, 0])], &rising)],
        vec![],
    );
    let coarse = |c: usize, i: i64, _: i64| if c == 0 { 1.0 } else { 3.0 - centre(i, 0.25) };
    let fine = |c: usize, i: i64, _: i64| if c == 0 { 1.0 } else { 3.0 - centre(i, 0.125) };
    write(
        &paths[1],
        0.2,
        &["density", "pressure"],
        &[
            (g8.clone(), vec![IndexBox::new([0, 0, 0], [7, 3, 0])], &coarse),
            (g8.refine(2), vec![IndexBox::new([4, 2, 0], [11, 5, 0])], &fine),
        ],
        vec![],
    );
    let slow = |c: usize, i: i64, _: i64| if c == 0 { 1.0 } else { 5.0 + 0.5 * centre(i, 0.5) };
    write(
        &paths[2],
        0.3,
        &["density", "pressure"],
        &[(g4, vec![IndexBox::new([0, 0, 0], [3, 1, 0])], &slow)],
        vec![],
    );
    paths
}

/// Measured: the 16 rows of the 16 x 8 finest grid, every value equal (bitwise, after
/// the CSV's 17 digits) to the profile at the centre of the cell covering it in each
/// plotfile; header `position,t=0.1,t=0.2,t=0.3`. The PNG is 640 x 480 with pixels of
/// all three curve colours (measured counts printed; bound > 0 each).
#[test]
fn a_series_gives_one_column_per_time_and_a_plot() {
    let dir = scratch("columns");
    let paths = three_plotfiles(&dir);
    let png = dir.join("p.png");
    let mut args: Vec<&str> = vec!["lineout", "--field", "pressure", "--plot", png.to_str().unwrap()];
    args.extend(paths.iter().map(|p| p.to_str().unwrap()));
    let out = amr(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("position,t=0.1,t=0.2,t=0.3"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 16);
    for (i, row) in rows.iter().enumerate() {
        let i = i as i64;
        let x = centre(i, 0.125);
        let second = if (4..12).contains(&i) {
            3.0 - centre(i, 0.125)
        } else {
            3.0 - centre(i / 2, 0.25)
        };
        let expected = [
            x,
            1.0 + 2.0 * centre(i / 2, 0.25),
            second,
            5.0 + 0.5 * centre(i / 4, 0.5),
        ];
        assert_eq!(row[..], expected[..], "row {i}");
    }

    let (w, h, pixels) = read_png(&png);
    assert_eq!((w, h), (640, 480));
    // Inside the plot area left of the legend (columns 101..480, rows 41..420).
    let count = |c: [u8; 3]| {
        (41..420usize)
            .flat_map(|y| (101..480usize).map(move |x| (x, y)))
            .filter(|&(x, y)| pixels[3 * (y * 640 + x)..3 * (y * 640 + x) + 3] == c)
            .count()
    };
    let counts: Vec<usize> = apps::curves::COLOURS[..3].iter().map(|&c| count(c)).collect();
    eprintln!("curve colour pixels {counts:?}");
    assert!(counts.iter().all(|&n| n > 0), "{counts:?}");

    // One plotfile keeps the one-plotfile CSV (x,FIELD, the finest data's cells).
    let one = amr(&["lineout", "--field", "pressure", paths[1].to_str().unwrap()]);
    assert!(one.status.success(), "{}", stderr(&one));
    let text = String::from_utf8(one.stdout).unwrap();
    assert!(text.starts_with("x,pressure\n"), "{text}");
    // 2 coarse + 8 fine + 2 coarse cells along the line.
    assert_eq!(text.lines().count(), 1 + 12);
}

/// A plotfile on [0, 4] x [0, 1] with one on [0, 2] x [0, 1]: exit 1, both named.
#[test]
fn different_domains_are_refused_by_name() {
    let dir = scratch("domains");
    let paths = three_plotfiles(&dir);
    let wide = dir.join("wide");
    let g = Geometry::new(2, [8, 4, 1], [0.0; 3], [4.0, 1.0, 1.0], [false; 3]);
    let value = |_: usize, _: i64, _: i64| 1.0;
    write(
        &wide,
        0.5,
        &["density", "pressure"],
        &[(g, vec![IndexBox::new([0, 0, 0], [7, 3, 0])], &value)],
        vec![],
    );
    let (a, b) = (paths[0].to_str().unwrap(), wide.to_str().unwrap());
    let out = amr(&["lineout", "--field", "pressure", a, b]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    eprintln!("{err}");
    assert!(
        err.contains("different domains") && err.contains(a) && err.contains(b),
        "{err}"
    );
}

/// `amr plot` over two plotfiles with `-o DIR/s_{}.png`: frames `s_0000.png` and
/// `s_0001.png`, both decoding, of their plotfiles' own sizes (98 x 80 and 106 x 80)
/// and pixels; into an existing directory: `frame0000.png`, `frame0001.png`.
/// Without `{}` (and not a directory) two plotfiles are refused with exit 1.
#[test]
fn plot_over_a_series_writes_numbered_frames() {
    let dir = scratch("frames");
    let paths = three_plotfiles(&dir);
    let (a, b) = (paths[0].to_str().unwrap(), paths[1].to_str().unwrap());
    let pattern = dir.join("s_{}.png");
    let out = amr(&[
        "plot",
        a,
        b,
        "--field",
        "pressure",
        "--schlieren",
        "-o",
        pattern.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (w0, h0, p0) = read_png(&dir.join("s_0000.png"));
    let (w1, h1, p1) = read_png(&dir.join("s_0001.png"));
    // The one-level 8 x 4 plotfile and the two-level one (16 x 8 finest grid) give
    // images of their own finest resolution plus the colour bar: measured 98 x 80 and
    // 106 x 80.
    eprintln!("frames {w0} x {h0} and {w1} x {h1}");
    assert_eq!(h0, h1);
    assert!(w1 > w0, "{w0} {w1}");
    assert_ne!(p0, p1);
    assert!(!dir.join("s_0002.png").exists());

    let frames = dir.join("frames");
    std::fs::create_dir(&frames).unwrap();
    let out = amr(&["plot", a, b, "--field", "pressure", "-o", frames.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (name, w) in [("frame0000.png", w0), ("frame0001.png", w1)] {
        assert_eq!(read_png(&frames.join(name)).0, w, "{name}");
    }

    let flat = dir.join("one.png");
    let out = amr(&["plot", a, b, "--field", "pressure", "-o", flat.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("{}"), "{}", stderr(&out));
    assert!(!flat.exists());
}
