//! `amr pyrometry` against answers computed here without it: a uniform field is its own
//! grey body; a two-temperature field gives the fit of an independent radiance sum and
//! brute-force search, biased toward the hot part; a two-level plotfile weighs its cells
//! as the equivalent uniform fine plotfile does; several plotfiles give one row each, in
//! order, and a PNG; bad input is refused by name with exit status 1.

mod support;

use amr::geometry::{Geometry, IndexBox};
use std::path::{Path, PathBuf};
use support::{amr, scratch, stderr, write};

/// A one-level 16 x 8 plotfile on [0, 2] x [0, 1] with the temperature `t(i, j)`.
fn uniform(dir: &Path, time: f64, t: &dyn Fn(i64, i64) -> f64) {
    let geom = Geometry::new(2, [16, 8, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let value = |c: usize, i: i64, j: i64| if c == 0 { 1.0 } else { t(i, j) };
    let boxes = vec![IndexBox::new([0, 0, 0], [15, 7, 0])];
    write(dir, time, &["density", "temperature"], &[(geom, boxes, &value)], vec![]);
}

/// The rows of `amr pyrometry ARGS` (it must succeed): header and values.
fn pyrometry(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut all = vec!["pyrometry"];
    all.extend(args);
    let out = amr(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Measured: T = 1500.0000000000107 K (relative error 7e-15, bound 1e-8), emissivity
/// 1 - 9e-14 (bound 1e-8); peak and mean 1500 K.
#[test]
fn a_uniform_field_is_its_own_grey_body() {
    let dir = scratch("uniform");
    let p = dir.join("plt");
    uniform(&p, 1e-9, &|_, _| 1500.0);
    let (header, rows) = pyrometry(&[p.to_str().unwrap()]);
    assert_eq!(header[..3], ["time", "temperature", "emissivity"]);
    let r = &rows[0];
    eprintln!("T = {:e}, eps = {:e}", r[1], r[2]);
    assert_eq!(r[0], 1e-9);
    assert!(rel(r[1], 1500.0) < 1e-8, "T = {}", r[1]);
    assert!((r[2] - 1.0).abs() < 1e-8, "eps = {}", r[2]);
    assert_eq!((r[3], r[4]), (1500.0, 1500.0), "peak and mean");
}

/// Planck's law with the constants written out here (CODATA 2018, exact).
fn planck(lambda: f64, t: f64) -> f64 {
    let (h, c, k) = (6.62607015e-34, 299792458.0, 1.380649e-23);
    2.0 * h * c * c / lambda.powi(5) / ((h * c / (lambda * k * t)).exp() - 1.0)
}

/// The least-squares grey body of `l` at `lambdas`, found by brute force: the residual
/// with the best emissivity at every 0.1 K over [100, 10000] K, then golden section
/// between the neighbours of the best.
fn brute_force_fit(lambdas: &[f64], l: &[f64]) -> (f64, f64) {
    let eps = |t: f64| {
        let b: Vec<f64> = lambdas.iter().map(|&x| planck(x, t)).collect();
        let lb: f64 = l.iter().zip(&b).map(|(l, b)| l * b).sum();
        lb / b.iter().map(|b| b * b).sum::<f64>()
    };
    let residual = |t: f64| {
        let e = eps(t);
        lambdas
            .iter()
            .zip(l)
            .map(|(&x, l)| (l - e * planck(x, t)).powi(2))
            .sum::<f64>()
    };
    let best = (1000..100000)
        .map(|i| i as f64 * 0.1)
        .min_by(|a, b| residual(*a).total_cmp(&residual(*b)))
        .unwrap();
    let (mut a, mut b) = (best - 0.1, best + 0.1);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-9 * best {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if residual(c) < residual(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let t = 0.5 * (a + b);
    (t, eps(t))
}

/// A quarter of the area at T2 = 3000 K, the rest at T1 = 1000 K (and, a mixture whose
/// cold part shows in the band, T1 = 2000 K), band 400-800 nm, against the fit of an
/// independent radiance sum and brute-force search (bound 1e-6 relative on T and eps).
/// Measured: 1000/3000 K: T = 2999.98611 K (independent differs by 1.2e-11 relative),
/// eps = 0.2500096 (8.4e-11); 2000/3000 K: T = 2901.41143 K (9.4e-10), eps = 0.3483102
/// (6.8e-9), the brute-force search's own resolution. The fit
/// lies between T1 and T2 and above the area mean (1500 K, 2250 K): at 1000 K the cold
/// three quarters add only 1.4e-2 K of bias to the hot quarter's 3000 K.
#[test]
fn two_temperatures_give_the_independent_fit_biased_hot() {
    let dir = scratch("two");
    for (n, (t1, t2, f2)) in [(1000.0, 3000.0, 0.25), (2000.0, 3000.0, 0.25)].into_iter().enumerate() {
        let p = dir.join(format!("plt{n}"));
        uniform(&p, 0.0, &|i, _| if i < 4 { t2 } else { t1 });
        let (_, rows) = pyrometry(&[p.to_str().unwrap()]);
        let (t, eps, mean) = (rows[0][1], rows[0][2], rows[0][4]);
        let lambdas: Vec<f64> = (0..100).map(|i| 400e-9 + 400e-9 * i as f64 / 99.0).collect();
        let l: Vec<f64> = lambdas
            .iter()
            .map(|&x| (1.0 - f2) * planck(x, t1) + f2 * planck(x, t2))
            .collect();
        let (te, ee) = brute_force_fit(&lambdas, &l);
        eprintln!(
            "{t1}/{t2} K: T = {t:e} (independent {te:e}, rel {:e}), eps = {eps:e} (independent {ee:e}, rel {:e}), mean {mean}",
            rel(t, te),
            rel(eps, ee)
        );
        assert!(rel(t, te) < 1e-6 && rel(eps, ee) < 1e-6);
        assert_eq!(mean, (1.0 - f2) * t1 + f2 * t2);
        assert!(t > t1 && t < t2 && t > mean, "T = {t}");
    }
}

/// Level 0 of 8 x 4 cells at 1000 K (5000 K under the fine patch, which must hide it),
/// level 1 on the fine box (4..11, 2..5) with a hot gradient 1500-2700 K, against the
/// uniform 16 x 8 plotfile of the same composite data. Measured: identical rows
/// (relative difference 0, bound 1e-12).
#[test]
fn a_two_level_plotfile_weighs_as_its_uniform_fine_equivalent() {
    let dir = scratch("amr");
    let (two, fine) = (dir.join("two"), dir.join("fine"));
    let hot = |i: i64, j: i64| 1500.0 + 150.0 * (i - 4) as f64 + 40.0 * (j - 2) as f64;
    let in_patch = |i: i64, j: i64| (4..12).contains(&i) && (2..6).contains(&j);
    let geom0 = Geometry::new(2, [8, 4, 1], [0.0; 3], [2.0, 1.0, 1.0], [false; 3]);
    let geom1 = geom0.refine(2);
    let coarse = |c: usize, i: i64, j: i64| match c {
        0 => 1.0,
        _ if in_patch(2 * i, 2 * j) => 5000.0,
        _ => 1000.0,
    };
    let fine_value = |c: usize, i: i64, j: i64| if c == 0 { 1.0 } else { hot(i, j) };
    write(
        &two,
        2e-9,
        &["density", "temperature"],
        &[
            (geom0, vec![IndexBox::new([0, 0, 0], [7, 3, 0])], &coarse),
            (geom1, vec![IndexBox::new([4, 2, 0], [11, 5, 0])], &fine_value),
        ],
        vec![],
    );
    uniform(&fine, 2e-9, &|i, j| if in_patch(i, j) { hot(i, j) } else { 1000.0 });
    let args = ["--above", "1200,2000"];
    let (_, a) = pyrometry(&[&[two.to_str().unwrap()], &args[..]].concat());
    let (_, b) = pyrometry(&[&[fine.to_str().unwrap()], &args[..]].concat());
    eprintln!("two-level {:?}\nuniform   {:?}", a[0], b[0]);
    for (x, y) in a[0].iter().zip(&b[0]) {
        assert!((x - y).abs() <= 1e-12 * y.abs(), "{x} against {y}");
    }
    // 32 of the 128 cells are in the patch, all above 1200 K; 11 of them above 2000 K
    // (150 (i - 4) + 40 (j - 2) > 500).
    let above_2000 = (4..12)
        .flat_map(|i| (2..6).map(move |j| (i, j)))
        .filter(|&(i, j)| hot(i, j) > 2000.0)
        .count() as f64;
    assert_eq!(a[0][5], 32.0 / 128.0);
    assert_eq!(a[0][6], above_2000 / 128.0);
    assert_eq!(a[0][3], hot(11, 5), "peak");
}

/// Three plotfiles given out of time order: rows in the order given with their times
/// and temperatures (1000, 2000, 1500 K, each to 1e-8); `--plot` writes a 640 x 480
/// PNG. Refused with exit 1 and a message naming it: a plotfile without `temperature`,
/// one that does not exist, a reversed and a malformed `--band`, `--material` on a
/// single-material plotfile, `--bins 0`, a field at 0 K (no radiance to fit).
#[test]
fn a_series_gives_rows_in_order_a_plot_and_clear_errors() {
    let dir = scratch("series");
    let times = [3e-9, 1e-9, 2e-9];
    let temps = [1500.0, 1000.0, 2000.0];
    let paths: Vec<PathBuf> = (0..3).map(|n| dir.join(format!("plt{n}"))).collect();
    for n in 0..3 {
        uniform(&paths[n], times[n], &|_, _| temps[n]);
    }
    let png = dir.join("t.png");
    let mut args: Vec<&str> = paths.iter().map(|p| p.to_str().unwrap()).collect();
    args.extend(["--plot", png.to_str().unwrap()]);
    let (_, rows) = pyrometry(&args);
    assert_eq!(rows.len(), 3);
    for n in 0..3 {
        assert_eq!(rows[n][0], times[n]);
        assert!(rel(rows[n][1], temps[n]) < 1e-8, "{:?}", rows[n]);
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (640, 480));

    let cold = dir.join("no_temperature");
    let geom = Geometry::new(2, [4, 4, 1], [0.0; 3], [1.0; 3], [false; 3]);
    let value = |_: usize, _: i64, _: i64| 1.0;
    write(
        &cold,
        0.0,
        &["density"],
        &[(geom, vec![IndexBox::new([0, 0, 0], [3, 3, 0])], &value)],
        vec![],
    );
    let p0 = paths[0].to_str().unwrap();
    let missing = dir.join("missing");
    let dark = dir.join("dark");
    uniform(&dark, 0.0, &|_, _| 0.0);
    let cases: [(Vec<&str>, &str); 7] = [
        (vec![p0, cold.to_str().unwrap()], "no `temperature` field"),
        (vec![missing.to_str().unwrap()], "missing"),
        (vec![p0, "--band", "800e-9:400e-9"], "--band `800e-9:400e-9`"),
        (vec![p0, "--band", "400nm"], "--band `400nm`"),
        (vec![p0, "--material", "hmx"], "no `material` field"),
        (vec![p0, "--bins", "0"], "--bins"),
        (vec![dark.to_str().unwrap()], "radiate nothing"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["pyrometry"];
        all.extend(&args);
        let out = amr(&all);
        let message = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {message}");
        assert!(message.contains(expected), "{args:?}: {message}");
        assert!(!message.contains("panicked"), "{message}");
        if expected == "no `temperature` field" {
            assert!(message.contains("no_temperature"), "names the file: {message}");
        }
    }
}

/// A plotfile with a `material` field (0 binder at 1000 K, 1 hmx at 2500 K, -1 void at
/// 0 K) and a `material_names` list: `--material hmx` sees 2500 K alone (T to 1e-8,
/// eps 1 to 1e-8); an unknown name is refused; without the list `--material` is refused.
#[test]
fn material_selection_uses_the_plotfiles_names() {
    let dir = scratch("material");
    let (with, without) = (dir.join("with"), dir.join("without"));
    let geom = Geometry::new(2, [8, 8, 1], [0.0; 3], [1.0; 3], [false; 3]);
    let material = |i: i64| match i {
        0..=1 => -1.0,
        2..=4 => 0.0,
        _ => 1.0,
    };
    let value = |c: usize, i: i64, _: i64| match (c, material(i)) {
        (0, m) => m,
        (_, m) if m < 0.0 => 0.0,
        (_, 0.0) => 1000.0,
        _ => 2500.0,
    };
    for (dir, extra) in [
        (&with, vec![("material_names".to_string(), "binder\nhmx\n".to_string())]),
        (&without, vec![]),
    ] {
        write(
            dir,
            0.0,
            &["material", "temperature"],
            &[(geom.clone(), vec![IndexBox::new([0, 0, 0], [7, 7, 0])], &value)],
            extra,
        );
    }
    let (_, rows) = pyrometry(&[with.to_str().unwrap(), "--material", "hmx"]);
    assert!(
        rel(rows[0][1], 2500.0) < 1e-8 && (rows[0][2] - 1.0).abs() < 1e-8,
        "{:?}",
        rows[0]
    );
    let (_, rows) = pyrometry(&[with.to_str().unwrap(), "--material", "binder", "--material", "hmx"]);
    assert_eq!(
        rows[0][4],
        (3.0 * 1000.0 + 3.0 * 2500.0) / 6.0,
        "mean of binder and hmx"
    );
    for (p, name, expected) in [
        (&with, "steel", "no such material"),
        (&without, "hmx", "no material names"),
    ] {
        let out = amr(&["pyrometry", p.to_str().unwrap(), "--material", name]);
        assert_eq!(out.status.code(), Some(1));
        assert!(stderr(&out).contains(expected), "{}", stderr(&out));
    }
}
