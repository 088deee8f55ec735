//! Flyer-plate impact with solids in the multi-material module (issue #14): plates of
//! the material library meeting across sharp interfaces, free surfaces into void.
//!
//! - `flyer_al_al_1d.ron`: Wilkins's aluminium plates at 800 m/s, the elastic and
//!   plastic states between them against Wilkins's (verification.md), then the
//!   releases from both free surfaces and the plates parting.
//! - `flyer_estane_1d.ron`: the paper's aluminium flyer at 3000 m/s on Estane: the
//!   interface at the impedance match of `amr impact`, the flyer's release arriving
//!   when the characteristic analysis says, contact through 30 ns, the binder's free
//!   surface.

use amr::plotfile::read_plotfile;
use apps::postprocess::lineout_cells;
use physics::materials::eos::Eos;
use physics::materials::{hugoniot_state, impedance_match, load_material};
use physics::solid::Solid;
use verification::harness::{composite_field_1d, crossing, input, mean_over, run, Ran};

/// The fields of a 1-D multi-material run on its composite grid, cell by cell.
struct Profile {
    time: f64,
    /// `(x_lo, x_hi)` of each cell.
    cells: Vec<(f64, f64)>,
    material: Vec<f64>,
    velocity: Vec<f64>,
    /// The total stress sigma_xx (`stress_xx`: -p + S_xx).
    sigma: Vec<f64>,
    pressure: Vec<f64>,
    density: Vec<f64>,
}

const FIELDS: [&str; 5] = ["material", "x_velocity", "stress_xx", "pressure", "density"];

impl Profile {
    fn from_columns(time: f64, cells: Vec<(f64, f64)>, mut columns: Vec<Vec<f64>>) -> Self {
        let mut take = || columns.remove(0);
        Profile {
            time,
            cells,
            material: take(),
            velocity: take(),
            sigma: take(),
            pressure: take(),
            density: take(),
        }
    }

    /// At the end of a run.
    fn last(out: &Ran) -> Self {
        let columns: Vec<Vec<(f64, f64, f64)>> = FIELDS.iter().map(|f| composite_field_1d(out, f)).collect();
        let cells = columns[0].iter().map(|c| (c.0, c.1)).collect();
        let values = columns.iter().map(|c| c.iter().map(|v| v.2).collect()).collect();
        Profile::from_columns(out.summary.final_time, cells, values)
    }

    /// Every plotfile a run wrote, in time order.
    fn series(out: &Ran) -> Vec<Self> {
        let mut dirs: Vec<_> = std::fs::read_dir(&*out.dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("plt"))
            .collect();
        dirs.sort();
        dirs.iter()
            .map(|d| {
                let pf = read_plotfile(d).unwrap();
                let columns: Vec<Vec<(f64, f64, f64)>> =
                    FIELDS.iter().map(|f| lineout_cells(&pf, f, 0, &[]).unwrap()).collect();
                let cells = columns[0].iter().map(|c| (c.0 - 0.5 * c.1, c.0 + 0.5 * c.1)).collect();
                let values = columns.iter().map(|c| c.iter().map(|v| v.2).collect()).collect();
                Profile::from_columns(pf.time, cells, values)
            })
            .collect()
    }

    fn profile(&self, values: &[f64]) -> Vec<(f64, f64, f64)> {
        self.cells.iter().zip(values).map(|(c, v)| (c.0, c.1, *v)).collect()
    }

    fn dx(&self) -> f64 {
        self.cells[0].1 - self.cells[0].0
    }

    /// The cell of material `a` whose right neighbour is material `b` (-1: void).
    fn interface(&self, a: f64, b: f64) -> Option<usize> {
        (0..self.material.len() - 1).find(|&i| self.material[i] == a && self.material[i + 1] == b)
    }

    /// The cells of material `m`.
    fn of(&self, m: f64) -> impl Iterator<Item = usize> + '_ {
        (0..self.material.len()).filter(move |&i| self.material[i] == m)
    }
}

/// Values in scientific notation, for the measurements the tests print.
fn sci(values: &[f64]) -> String {
    let v: Vec<String> = values.iter().map(|v| format!("{v:.2e}")).collect();
    v.join(", ")
}

fn relative(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The last row of the run's totals against its first, by name.
fn drift(out: &Ran, name: &str) -> f64 {
    let totals = out
        .summary
        .totals
        .as_ref()
        .expect("a multi-material run reports totals");
    let c = totals.names.iter().position(|n| n == name).expect("named total");
    totals.relative_drift[c]
}

// Wilkins's states (verification.md): symmetric impact at 800 m/s, velocities of the
// plastic state in the frame of the undisturbed plate.
const PLASTIC_SPEED: f64 = 5908.5;
const PLASTIC_U: f64 = 400.0;
const PLASTIC_RHO: f64 = 2985.6;
const PLASTIC_P: f64 = 6.436e9;
const PLASTIC_SIGMA: f64 = -6.636e9;
const ELASTIC_SPEED: f64 = 6490.0;
const ELASTIC_U: f64 = 35.2;
const ELASTIC_SIGMA: f64 = -0.636e9;

/// At 0.5 us, before any release: the plastic state on both sides of the interface,
/// the precursor ahead of the target's plastic shock, both fronts where Wilkins's
/// speeds put them.
#[test]
fn flyer_al_al_1d_states_between_the_plates() {
    let t = 0.5e-6;
    let out = run(
        "verification/flyer_al_al_1d.ron",
        "flyer_al_al_states",
        &[format!("time.final_time={t}")],
    );
    let s = Profile::last(&out);
    let dx = s.dx();
    let x_impact = 0.006;
    let interface = x_impact + PLASTIC_U * t;
    let target_shock = x_impact + PLASTIC_SPEED * t;
    let flyer_shock = x_impact + (800.0 - PLASTIC_SPEED) * t;
    let precursor = x_impact + ELASTIC_SPEED * t;
    let margin = 3.0 * dx;
    let mut worst: f64 = 0.0;
    for (what, a, b) in [
        ("flyer", flyer_shock + margin, interface - margin),
        ("target", interface + margin, target_shock - margin),
    ] {
        let mean = |v: &[f64]| mean_over(&s.profile(v), a, b, 20);
        let errors = [
            relative(mean(&s.velocity), PLASTIC_U),
            relative(mean(&s.density), PLASTIC_RHO),
            relative(mean(&s.pressure), PLASTIC_P),
            relative(mean(&s.sigma), PLASTIC_SIGMA),
        ];
        eprintln!(
            "{what} plastic state: relative errors u, rho, p, sigma_xx {}",
            sci(&errors)
        );
        worst = errors.iter().fold(worst, |w, e| w.max(*e));
    }
    assert!(worst < 1e-3, "plastic state off by {worst:e}");
    let precursor_window = |v: &[f64]| mean_over(&s.profile(v), target_shock + margin, precursor - margin, 5);
    let (u, sigma) = (precursor_window(&s.velocity), precursor_window(&s.sigma));
    eprintln!("precursor: u {u:.3} (Wilkins {ELASTIC_U}), sigma_xx {sigma:.4e} (Wilkins {ELASTIC_SIGMA:e})");
    assert!(relative(u, ELASTIC_U) < 0.02 && relative(sigma, ELASTIC_SIGMA) < 0.02);
    let u_profile = s.profile(&s.velocity);
    let plastic_front = crossing(&u_profile, 0.5 * (PLASTIC_U + ELASTIC_U), interface, 0.016);
    let elastic_front = crossing(&u_profile, 0.5 * ELASTIC_U, target_shock, 0.016);
    let flyer_precursor = x_impact + (800.0 - ELASTIC_SPEED) * t;
    let flyer_front = crossing(
        &u_profile,
        800.0 - 0.5 * (PLASTIC_U + ELASTIC_U),
        flyer_precursor - margin,
        interface,
    );
    let off = [
        (plastic_front - target_shock) / dx,
        (elastic_front - precursor) / dx,
        (flyer_front - flyer_shock) / dx,
    ];
    eprintln!("fronts from Wilkins's (cells): target plastic, precursor, flyer plastic {off:.2?}");
    assert!(off.iter().all(|o| o.abs() < 2.0));
    let interface_at = s.interface(0.0, 1.0).expect("flyer and target in contact");
    let placed = (s.cells[interface_at].1 - interface) / dx;
    eprintln!("interface from x0 + 400 t: {placed:.2} cells");
    assert!(placed.abs() < 1.0);
}

/// At 2.4 us (the end of the deck, before the flyer's release reaches the target's free
/// surface, at about 3 us): the flyer has been released by its rear free surface and is free of
/// stress, nearly at rest (the elastic-plastic release leaves it a few m/s); the plates
/// hold no tension between them and part; the target's free surface has taken the
/// pulse and moves at about twice the particle velocity. Masses, energy and momentum
/// drift (the ghost-fluid method is not conservative) are bounded.
#[test]
fn flyer_al_al_1d_release_and_separation() {
    let out = run("verification/flyer_al_al_1d.ron", "flyer_al_al_release", &[]);
    let s = Profile::last(&out);
    let flyer: Vec<usize> = s.of(0.0).collect();
    let stress = flyer.iter().map(|&i| s.sigma[i].abs()).fold(0.0, f64::max);
    let mass: f64 = flyer.iter().map(|&i| s.density[i]).sum();
    let u_flyer = flyer.iter().map(|&i| s.density[i] * s.velocity[i]).sum::<f64>() / mass;
    eprintln!("flyer at 2.4 us: largest |sigma_xx| {stress:.3e} Pa, mean velocity {u_flyer:.3} m/s");
    assert!(
        stress < 0.01 * PLASTIC_SIGMA.abs(),
        "the released flyer still holds {stress:e} Pa"
    );
    assert!(u_flyer.abs() < 0.02 * 800.0);
    let i = s
        .interface(0.0, 1.0)
        .expect("the plates touch (part by less than a cell)");
    let (sigma_f, sigma_t) = (s.sigma[i], s.sigma[i + 1]);
    let u_target = s.velocity[i + 1];
    eprintln!(
        "interface: sigma_xx {sigma_f:.3e} | {sigma_t:.3e} Pa, velocity {:.3} | {u_target:.3} m/s",
        s.velocity[i]
    );
    assert!(sigma_f.abs().max(sigma_t.abs()) < 0.01 * PLASTIC_SIGMA.abs());
    assert!(u_target >= u_flyer, "the plates must part, not pull on each other");
    let rear = s.interface(1.0, -1.0).expect("the target's free surface");
    let u_free = s.velocity[rear];
    eprintln!("target free surface: {u_free:.2} m/s (twice the particle velocity: 800)");
    assert!(relative(u_free, 2.0 * PLASTIC_U) < 0.02);
    let drifts: Vec<f64> = ["mass_flyer", "mass_target", "total_energy", "momentum_x"]
        .iter()
        .map(|n| drift(&out, n))
        .collect();
    eprintln!(
        "drift of mass_flyer, mass_target, total_energy, momentum_x: {}",
        sci(&drifts)
    );
    assert!(drifts.iter().all(|d| *d < 0.01));
}

/// The impedance match and the flyer's release time of `flyer_estane_1d.ron` from the
/// material library: the interface velocity of `amr impact`, and the time the
/// release from the flyer's rear free surface reaches the interface. The shock
/// crosses the flyer (thickness L) at Us relative to it, in t1 = L / Us; the release
/// head then crosses the compressed flyer, L rho0 / rho1 thick, at the shocked
/// aluminium's longitudinal sound speed relative to it.
fn estane_impact() -> (f64, f64) {
    let al = load_material(&input("materials/aluminum.ron")).unwrap();
    let estane = load_material(&input("materials/estane.ron")).unwrap();
    let matched = impedance_match(&al, &estane, 3000.0).unwrap();
    let shocked = hugoniot_state(&al, 3000.0 - matched.interface_velocity).unwrap();
    let length = 25e-6;
    let t1 = length / shocked.shock_velocity;
    let solid = Solid::new(1, al.clone());
    let (cl2, _) = solid.longitudinal_sound_speed_sq(shocked.density, shocked.energy, shocked.pressure);
    let compressed = length * al.eos.reference_density() / shocked.density;
    (matched.interface_velocity, t1 + compressed / cl2.sqrt())
}

/// The paper's flyer: interface velocity, release arrival, contact, free surface.
#[test]
fn flyer_estane_1d_impedance_match_release_and_contact() {
    let (matched, arrival) = estane_impact();
    let out = run(
        "verification/flyer_estane_1d.ron",
        "flyer_estane",
        &["output.plot_every_time=0.1e-9".into()],
    );
    let series = Profile::series(&out);
    let interface_velocity = |s: &Profile| {
        let i = s.interface(0.0, 1.0).expect("flyer and binder in contact");
        0.5 * (s.velocity[i] + s.velocity[i + 1])
    };
    // Between 1 ns (the start-up of the impact spread over the first cells) and the
    // release's arrival.
    let plateau: Vec<f64> = series
        .iter()
        .filter(|s| s.time >= 1e-9 && s.time <= arrival - 0.5e-9)
        .map(interface_velocity)
        .collect();
    let worst = plateau.iter().map(|u| relative(*u, matched)).fold(0.0, f64::max);
    eprintln!(
        "interface velocity before the release: {:.1}..{:.1} m/s, impedance match {matched:.1}, worst {worst:.2e}",
        plateau.iter().copied().fold(f64::INFINITY, f64::min),
        plateau.iter().copied().fold(0.0, f64::max)
    );
    assert!(worst < 0.01);
    let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
    let slowed = series
        .iter()
        .find(|s| s.time > 1e-9 && interface_velocity(s) < mean * 0.99)
        .expect("the release reaches the interface")
        .time;
    eprintln!("release at the interface: {slowed:.3e} s (characteristics: {arrival:.3e} s)");
    assert!((slowed - arrival).abs() < 0.25e-9);
    // Contact: the interface is never void and stays compressive.
    for s in series.iter().filter(|s| s.time >= 0.5e-9) {
        let i = s
            .interface(0.0, 1.0)
            .unwrap_or_else(|| panic!("contact lost at {:e} s", s.time));
        assert!(s.sigma[i + 1] < 0.0, "tension at the interface at {:e} s", s.time);
    }
    // The binder's free surface once the shock has reached it (after 16.5 ns): free of
    // traction, and moving as the material beside it (its position against the
    // integral of that velocity).
    let late: Vec<&Profile> = series.iter().filter(|s| s.time >= 16.5e-9).collect();
    let surface = |s: &Profile| {
        let i = s.interface(1.0, -1.0).expect("binder rear surface");
        (s.cells[i].1, s.velocity[i], s.sigma[i])
    };
    let traction = late.iter().map(|s| surface(s).2.abs()).fold(0.0, f64::max);
    let moved = surface(late.last().unwrap()).0 - surface(late[0]).0;
    let integral: f64 = late
        .windows(2)
        .map(|w| 0.5 * (surface(w[0]).1 + surface(w[1]).1) * (w[1].time - w[0].time))
        .sum();
    eprintln!(
        "binder free surface: largest |sigma_xx| {traction:.3e} Pa; moved {moved:.4e} m, velocity integral {integral:.4e} m"
    );
    assert!(traction < 0.01 * 16e9);
    assert!(relative(moved, integral) < 0.02);
    let drifts: Vec<f64> = ["mass_flyer", "mass_binder", "total_energy", "momentum_x"]
        .iter()
        .map(|n| drift(&out, n))
        .collect();
    eprintln!(
        "drift of mass_flyer, mass_binder, total_energy, momentum_x: {}",
        sci(&drifts)
    );
    assert!(drifts.iter().all(|d| *d < 0.02));
}

/// `flyer_estane_1d.ron` laid along `axis` of a `dim`-D box four cells (two in 3-D)
/// wide across, periodic there, with the flyer `gap` m short of the binder (its
/// thickness kept), to time `t` at the fixed step `dt`.
fn estane_deck(axis: usize, dim: usize, gap: f64, t: f64, dt: f64) -> String {
    let across = if dim == 3 { 2 } else { 4 };
    let mut cells = vec![across; dim];
    cells[axis] = 880;
    let mut hi = vec![across as f64 * 0.25e-6; dim];
    hi[axis] = 220e-6;
    let lo = vec![0.0; dim];
    let names = ["x", "y", "z"];
    let boundaries: Vec<String> = (0..dim)
        .map(|d| {
            let bc = if d == axis { "Outflow" } else { "Periodic" };
            format!("{}: (lo: {bc}, hi: {bc})", names[d])
        })
        .collect();
    let slab = |a: f64, b: f64| {
        let (mut l, mut h) = (vec![-1.0; dim], vec![1.0; dim]);
        l[axis] = a;
        h[axis] = b;
        format!("Box(lo: {l:?}, hi: {h:?})")
    };
    let velocity = |u: f64| {
        let mut v = vec![0.0; dim];
        v[axis] = u;
        format!("{v:?}")
    };
    format!(
        r#"(
    geometry: (cells: {cells:?}, prob_lo: {lo:?}, prob_hi: {hi:?}),
    boundaries: ({}),
    amr: (max_grid_size: 64, blocking_factor: 2),
    time: (final_time: {t:e}, cfl: 0.5, fixed_dt: {dt:e}),
    physics: MultiMaterial(materials: [
        (name: "flyer", model: Solid(material: "aluminum")),
        (name: "binder", model: Solid(material: "estane")),
    ]),
    initial: Regions(
        background: (material: "void", density: 0.0, velocity: {}, pressure: 0.0),
        regions: [
            (shape: {}, state: (material: "flyer", density: 2785.0, velocity: {}, pressure: 0.0)),
            (shape: {}, state: (material: "binder", density: 1190.0, velocity: {}, pressure: 0.0)),
        ],
    ),
    output: (plot_initial: false),
)"#,
        boundaries.join(", "),
        velocity(0.0),
        slab(5e-6 - gap, 30e-6 - gap),
        velocity(3000.0),
        slab(30e-6, 130e-6),
        velocity(0.0),
    )
}

/// The flyer deck along y in 2-D and along z in 3-D gives the 1-D run's velocity on
/// every line along the axis (solids' normals, stresses and ghost values treat the axes
/// alike; the reinitialisation's pseudo-step counts every axis, which leaves round-off
/// differences).
#[test]
fn flyer_estane_along_y_and_z_equals_the_one_along_x() {
    // A thin 3-D box is mostly ghost cells (the module's ghost width is 6): a shorter
    // time there, past the impact's start-up and into the steady shocks.
    let dt = 5e-12;
    for (axis, dim, t) in [(1, 2, 1.5e-9), (2, 3, 0.3e-9)] {
        let one = run_text_profile(&format!("flyer-axis-x-{dim}"), &estane_deck(0, 1, 0.0, t, dt));
        let out = verification::harness::run_text(&format!("flyer-axis-{axis}"), &estane_deck(axis, dim, 0.0, t, dt));
        let names = ["x_velocity", "y_velocity", "z_velocity"];
        let u = verification::harness::plot_field(&out, 0, names[axis]);
        let domain = out.levels[0].geom.domain;
        let worst = domain
            .cells()
            .map(|q| (u[domain.offset(q)] - one.velocity[q[axis] as usize]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "flyer along axis {axis} in {dim}-D to {t:e} s: largest velocity difference from 1-D {worst:.2e} m/s"
        );
        assert!(worst < 1e-6 * 3000.0, "axis {axis}: {worst:e}");
    }
}

fn run_text_profile(name: &str, text: &str) -> Profile {
    Profile::last(&verification::harness::run_text(name, text))
}

/// A flyer 2 um short of the binder crosses the void gap in 2/3 ns and strikes it: from
/// then on the run is the one that starts in contact, 2/3 ns later (velocity profiles
/// within 1 % of the impact velocity in L1 after 4 ns of contact).
#[test]
fn flyer_closing_a_void_gap_strikes_as_one_in_contact() {
    let (gap, dt, contact_time) = (2e-6, 5e-12, 4e-9);
    let closing = gap / 3000.0;
    let touching = run_text_profile("flyer-contact", &estane_deck(0, 1, 0.0, contact_time, dt));
    let closed = run_text_profile(
        "flyer-gap",
        &estane_deck(0, 1, gap, contact_time + (closing / dt).round() * dt, dt),
    );
    let l1: f64 = touching
        .velocity
        .iter()
        .zip(&closed.velocity)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>()
        / touching.velocity.len() as f64;
    let i = closed.interface(0.0, 1.0).expect("the flyer struck the binder");
    let j = touching.interface(0.0, 1.0).expect("contact");
    eprintln!(
        "gap closed: mean |du| {l1:.3} m/s, interface velocity {:.1} vs {:.1} m/s, interface cell {i} vs {j}",
        closed.velocity[i + 1],
        touching.velocity[j + 1]
    );
    assert!(l1 < 0.01 * 3000.0 / 10.0, "mean velocity difference {l1} m/s");
    assert!(relative(closed.velocity[i + 1], touching.velocity[j + 1]) < 0.01);
    assert!(i.abs_diff(j) <= 1);
}

/// The impact at 30 degrees to the grid (`flyer_estane_30deg_2d.ron`, 1 um cells) has
/// the 1-D run's plateaus at the same cell size along the normal through the centre:
/// normal velocity and normal stress within 1 % in the flyer and the binder.
#[test]
fn flyer_estane_at_30_degrees_has_the_1d_plateaus() {
    let t = 3e-9;
    let one = Profile::last(&run(
        "verification/flyer_estane_1d.ron",
        "flyer-30-reference",
        &[format!("time.final_time={t}"), "geometry.cells=[220]".into()],
    ));
    let out = run("verification/flyer_estane_30deg_2d.ron", "flyer-30", &[]);
    let n = [30f64.to_radians().cos(), 30f64.to_radians().sin()];
    let (s0, centre) = (40e-6 * (n[0] + n[1]), [40e-6, 40e-6]);
    let field = |name: &str| verification::harness::plot_field(&out, 0, name);
    let (ux, uy) = (field("x_velocity"), field("y_velocity"));
    let (sxx, syy, sxy) = (field("stress_xx"), field("stress_yy"), field("dev_stress_xy"));
    let level = &out.levels[0];
    let (domain, dx) = (level.geom.domain, level.geom.dx());
    // Cells within 10 um of the normal through the centre, by their distance along it
    // from the initial interface.
    let mut line: Vec<(f64, f64, f64)> = domain
        .cells()
        .filter_map(|q| {
            let x = [(q[0] as f64 + 0.5) * dx[0], (q[1] as f64 + 0.5) * dx[1]];
            let across = -(x[0] - centre[0]) * n[1] + (x[1] - centre[1]) * n[0];
            (across.abs() < 10e-6).then(|| {
                let c = domain.offset(q);
                let un = ux[c] * n[0] + uy[c] * n[1];
                let snn = sxx[c] * n[0] * n[0] + 2.0 * sxy[c] * n[0] * n[1] + syy[c] * n[1] * n[1];
                (n[0] * x[0] + n[1] * x[1] - s0, un, snn)
            })
        })
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    let x0 = 30e-6;
    let mut worst: f64 = 0.0;
    // Flyer plateau (between its shock, -10.7 um, and the interface, +6.4 um) and
    // binder plateau (interface to the binder's shock, +19.2 um), two cells clear.
    for (a, b) in [(-8.5e-6, 4.4e-6), (8.5e-6, 17e-6)] {
        let mean = |values: &dyn Fn(&(f64, f64, f64)) -> f64, set: &[(f64, f64, f64)]| {
            let inside: Vec<f64> = set.iter().filter(|c| c.0 > a && c.0 < b).map(values).collect();
            assert!(inside.len() > 5, "window [{a:e}, {b:e}] holds too few cells");
            inside.iter().sum::<f64>() / inside.len() as f64
        };
        let reference: Vec<(f64, f64, f64)> = one
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| (0.5 * (c.0 + c.1) - x0, one.velocity[i], one.sigma[i]))
            .collect();
        let (u2, u1) = (mean(&|c| c.1, &line), mean(&|c| c.1, &reference));
        let (s2, s1) = (mean(&|c| c.2, &line), mean(&|c| c.2, &reference));
        eprintln!("plateau [{a:e}, {b:e}]: u_n {u2:.1} vs 1-D {u1:.1}; sigma_nn {s2:.4e} vs 1-D {s1:.4e}");
        worst = worst.max(relative(u2, u1)).max(relative(s2, s1));
    }
    assert!(worst < 0.01, "30-degree plateaus off the 1-D ones by {worst:e}");
}

/// `flyer_estane_amr_1d.ron` (three levels, the finest at the uniform deck's cells)
/// against the uniform run: the interface velocity before the release, the release's
/// arrival, the binder's shock at 10 ns and its free surface at 30 ns, at under 40 % of
/// the uniform run's cell-updates.
#[test]
fn flyer_estane_on_three_levels_matches_the_uniform_finest_run() {
    let plots = ["output.plot_every_time=0.1e-9".to_string()];
    let uniform = run("verification/flyer_estane_1d.ron", "flyer-uniform", &plots);
    let refined = run("verification/flyer_estane_amr_1d.ron", "flyer-amr", &plots);
    let measure = |out: &Ran| {
        let series = Profile::series(out);
        let interface_velocity = |s: &Profile| {
            let i = s.interface(0.0, 1.0).expect("flyer and binder in contact");
            0.5 * (s.velocity[i] + s.velocity[i + 1])
        };
        let plateau: Vec<f64> = series
            .iter()
            .filter(|s| s.time >= 1e-9 && s.time <= 6e-9)
            .map(interface_velocity)
            .collect();
        let mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
        let slowed = series
            .iter()
            .find(|s| s.time > 1e-9 && interface_velocity(s) < mean * 0.99)
            .expect("the release arrives")
            .time;
        let at = |t: f64| {
            series
                .iter()
                .find(|s| (s.time - t).abs() < 1e-12)
                .expect("a plotfile at t")
        };
        let s10 = at(10e-9);
        let pressure = s10.profile(&s10.pressure);
        let shock = crossing(
            &pressure,
            0.5 * s10.pressure[s10.interface(0.0, 1.0).unwrap() + 4],
            60e-6,
            130e-6,
        );
        let s30 = at(30e-9);
        let surface = s30.cells[s30.interface(1.0, -1.0).expect("binder surface")].1;
        (mean, slowed, shock, surface)
    };
    let (a, b) = (measure(&refined), measure(&uniform));
    let updates = |out: &Ran| out.summary.cell_updates.total as f64;
    let share = updates(&refined) / updates(&uniform);
    eprintln!(
        "three levels vs uniform: interface velocity {:.2} vs {:.2} m/s, release {:.3e} vs {:.3e} s, \
         binder shock at 10 ns {:.3e} vs {:.3e} m, free surface at 30 ns {:.4e} vs {:.4e} m; {:.1} % of the cell-updates",
        a.0,
        b.0,
        a.1,
        b.1,
        a.2,
        b.2,
        a.3,
        b.3,
        100.0 * share
    );
    let fine = 0.25e-6;
    assert!(relative(a.0, b.0) < 2e-3);
    assert!((a.1 - b.1).abs() < 0.15e-9);
    assert!((a.2 - b.2).abs() < 2.0 * fine && (a.3 - b.3).abs() < 2.0 * fine);
    assert!(share < 0.4, "{share} of the uniform run's cell-updates");
}

/// The refined flyer deck continued from a checkpoint writes the same bytes as the run
/// that went through, and one thread computes what two do; the 30-degree deck on
/// patches of 20 cells computes what it does on patches of 40 (each patch computes
/// what the whole level would).
#[test]
fn solid_interfaces_restart_threads_and_patch_layout_give_the_same_bytes() {
    let deck = "verification/flyer_estane_amr_1d.ron";
    let steps = |n: u64| {
        vec![
            format!("time.max_steps={n}"),
            "output.checkpoint_every_steps=6".into(),
            "output.plot_every_steps=12".into(),
        ]
    };
    let full =
        verification::harness::assert_restart_identity(deck, "flyer-restart", &steps(12), "chk00006.h5", "plt00012");
    verification::harness::assert_thread_identity(deck, "flyer-threads-1", &steps(12), &full);
    let layout = |size: u32| {
        let out = run(
            "verification/flyer_estane_30deg_2d.ron",
            &format!("flyer-30-grid-{size}"),
            &["time.max_steps=8".into(), format!("amr.max_grid_size={size}")],
        );
        verification::harness::plot_field(&out, 0, "y_velocity")
    };
    let (a, b) = (layout(40), layout(20));
    assert!(a == b, "patches of 20 cells compute another state than patches of 40");
}

/// The three materials of the paper in 2-D at small size (`three_solids_2d.ron` on
/// 2 um coarse cells): by 5 ns the shock has crossed the binder and the crystal, the
/// whole crystal is compressed, its pore has collapsed (no void left between the
/// flyer's rear and the block's far face), and every material's mass (volume fractions
/// of the level sets), the energy and the momentum stay within their bounds.
#[test]
fn three_solids_in_2d_run_to_the_shock_passage_over_the_crystal() {
    let out = run(
        "verification/three_solids_2d.ron",
        "three-solids-2d",
        &["geometry.cells=[20, 30]".into()],
    );
    assert_eq!(out.summary.final_time, 5e-9);
    let finest = out.levels.len() - 1;
    let field = |name: &str| verification::harness::plot_field(&out, finest, name);
    let (material, pressure, density) = (field("material"), field("pressure"), field("density"));
    let level = &out.levels[finest];
    let (domain, dx) = (level.geom.domain, level.geom.dx());
    // The finest level does not cover the domain: cells it leaves out are NaN.
    let cells: Vec<(f64, f64, f64, f64)> = domain
        .cells()
        .map(|q| {
            let c = domain.offset(q);
            ((q[1] as f64 + 0.5) * dx[1], material[c], pressure[c], density[c])
        })
        .filter(|c| !c.1.is_nan())
        .collect();
    for m in 0..3 {
        assert!(cells.iter().any(|c| c.1 == m as f64), "material {m} is gone");
    }
    let crystal: Vec<&(f64, f64, f64, f64)> = cells.iter().filter(|c| c.1 == 2.0).collect();
    let least = crystal.iter().map(|c| c.2).fold(f64::INFINITY, f64::min);
    let mean_density = crystal.iter().map(|c| c.3).sum::<f64>() / crystal.len() as f64;
    let pore = cells
        .iter()
        .filter(|c| c.1 == -1.0 && c.0 > 25e-6 && c.0 < 50e-6)
        .count();
    let drifts: Vec<f64> = [
        "mass_flyer",
        "mass_binder",
        "mass_crystal",
        "total_energy",
        "momentum_y",
    ]
    .iter()
    .map(|n| drift(&out, n))
    .collect();
    eprintln!(
        "three solids 2-D at 5 ns: least crystal pressure {least:.3e} Pa, mean crystal density {mean_density:.1}, \
         void cells left in the block {pore}; drift of the masses, energy, momentum_y {}",
        sci(&drifts)
    );
    assert!(least > 1e9, "part of the crystal is unshocked ({least:e} Pa)");
    assert!(mean_density > 1.05 * 1900.0);
    assert_eq!(pore, 0, "the pore has not collapsed");
    assert!(drifts[..3].iter().all(|d| *d < 0.02) && drifts[3..].iter().all(|d| *d < 0.05));
}

/// The 3-D smoke deck (a spherical crystal with a pore) runs its first steps with every
/// cell physical and every material in place.
#[test]
fn three_solids_in_3d_run() {
    let out = run(
        "verification/three_solids_3d.ron",
        "three-solids-3d",
        &["time.max_steps=4".into()],
    );
    assert_eq!(out.summary.steps, 4);
    let material = verification::harness::plot_field(&out, 0, "material");
    let count = |m: f64| material.iter().filter(|&&v| v == m).count() as f64;
    // The sphere in 2 um cells: 4/3 pi (10^3 - 3^3) um^3 / 8 um^3.
    let crystal = 4.0 / 3.0 * std::f64::consts::PI * (1000.0 - 27.0) / 8.0;
    eprintln!("3-D: {} crystal cells (sphere shell: {crystal:.0})", count(2.0));
    assert!(relative(count(2.0), crystal) < 0.1);
    assert!(count(0.0) > 0.0 && count(1.0) > 0.0);
}

/// A solid's criterion works per material: `von_mises` tags the cells of the material
/// present whose von Mises stress passes the threshold, never a cell of another
/// material or void beside it, where the flyer's ghost values carry its stress.
#[test]
fn solid_criteria_tag_only_the_material_present() {
    let out = run(
        "verification/flyer_estane_1d.ron",
        "flyer-criteria",
        &["time.final_time=3e-9".into()],
    );
    let physics = out.physics.module();
    let level = &out.levels[0];
    let geom = amr::physics::PatchGeometry {
        dim: 1,
        dx: level.geom.dx(),
        prob_lo: level.geom.prob_lo,
    };
    let (material, von_mises) = (
        verification::harness::plot_field(&out, 0, "material"),
        verification::harness::plot_field(&out, 0, "von_mises"),
    );
    let threshold = 1e8;
    let mut tagged = 0;
    for patch in &level.patches {
        let tags = physics
            .tag("von_mises", threshold, patch, &geom)
            .expect("a solid criterion");
        for (q, tag) in patch.valid.cells().zip(tags) {
            let c = level.geom.domain.offset(q);
            let want = material[c] >= 0.0 && von_mises[c] > threshold;
            assert_eq!(
                tag, want,
                "cell {q:?}: material {}, von Mises {:e}",
                material[c], von_mises[c]
            );
            tagged += usize::from(tag);
        }
    }
    eprintln!("von_mises > {threshold:e}: {tagged} cells tagged");
    assert!(tagged > 10);
}

/// Separation and re-contact (`flyer_recontact_1d.ron`): the Estane flyer is in
/// contact with the aluminium target at 10 ns, parts from it (a void gap of at least a
/// cell from 20 to 30 ns, the flyer moving back), is driven back by the pusher and is in
/// contact again from 40 to 50 ns, in compression at first, pushing the target on;
/// momentum is conserved within 2 %.
#[test]
fn flyer_separates_from_the_target_and_strikes_it_again() {
    let out = run("verification/flyer_recontact_1d.ron", "flyer-recontact", &[]);
    let series = Profile::series(&out);
    let at = |t: f64| {
        series
            .iter()
            .find(|s| (s.time - t).abs() < 1e-12)
            .expect("a plotfile at t")
    };
    let mean_velocity = |s: &Profile, m: f64| {
        let cells: Vec<usize> = s.of(m).collect();
        cells.iter().map(|&i| s.velocity[i]).sum::<f64>() / cells.len() as f64
    };
    assert!(at(10e-9).interface(1.0, 2.0).is_some(), "no contact at 10 ns");
    for t in [20e-9, 22.5e-9, 25e-9, 27.5e-9, 30e-9] {
        let s = at(t);
        assert!(
            s.interface(1.0, 2.0).is_none(),
            "flyer and target still touch at {t:e} s"
        );
        assert!(s.interface(1.0, -1.0).is_some() && s.interface(-1.0, 2.0).is_some());
    }
    let recoil = mean_velocity(at(22.5e-9), 1.0);
    for t in [40e-9, 45e-9, 50e-9] {
        let s = at(t);
        let i = s
            .interface(1.0, 2.0)
            .unwrap_or_else(|| panic!("no re-contact at {t:e} s"));
        assert!(
            t > 40e-9 || s.sigma[i + 1] < 0.0,
            "the re-contact is not compressive at {t:e} s"
        );
    }
    let (before, after) = (mean_velocity(at(30e-9), 2.0), mean_velocity(at(55e-9), 2.0));
    let momentum = drift(&out, "momentum_x");
    eprintln!(
        "flyer recoil {recoil:.1} m/s; target {before:.1} m/s before the re-contact, {after:.1} after; momentum drift {momentum:.2e}"
    );
    assert!(recoil < -300.0 && after > before + 150.0);
    assert!(momentum < 0.02);
}
