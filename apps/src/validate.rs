//! Physical and structural checks of a parsed deck, all of them: the sections here, the
//! physics section and the states' materials by the module the deck names
//! ([`modules::ModuleDeck`]), and the refinement criteria against the fields and
//! criteria of the built module. Each refusal names the field by its dotted path and
//! says why, so the user can fix the deck without reading code.
//!
//! Comparisons are written `!(x > 0.0)` on purpose: they also refuse NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::deck::{BoundaryDeck, Deck, InitialDeck, StateDeck};
use crate::modules;
use std::path::Path;

/// Why a deck is refused: the dotted path of the field and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    pub field: String,
    pub reason: String,
}

impl Refusal {
    /// The same refusal for the field `prefix.field` (what it refuses sits at `prefix`;
    /// an empty field becomes `prefix`).
    pub fn within(self, prefix: &str) -> Refusal {
        let field = if self.field.is_empty() {
            prefix.to_string()
        } else {
            format!("{prefix}.{}", self.field)
        };
        Refusal { field, ..self }
    }
}

pub(crate) fn refuse<T>(field: impl Into<String>, reason: impl Into<String>) -> Result<T, Refusal> {
    Err(Refusal {
        field: field.into(),
        reason: reason.into(),
    })
}

/// Checks everything the run relies on but the refinement criteria
/// ([`validate_criteria`], which needs a valid physics section); the first problem found
/// is returned.
pub fn validate(deck: &Deck) -> Result<(), Refusal> {
    let dim = deck.dim();
    let g = &deck.geometry;
    if !(1..=3).contains(&dim) {
        return refuse(
            "geometry.cells",
            format!("has {dim} entries; a problem has 1, 2 or 3 axes"),
        );
    }
    if g.prob_lo.len() != dim || g.prob_hi.len() != dim {
        return refuse(
            "geometry",
            format!("prob_lo and prob_hi need {dim} entries, one per axis of `cells`"),
        );
    }
    for d in 0..dim {
        if g.cells[d] < 1 {
            return refuse(
                format!("geometry.cells.{d}"),
                "must be at least 1: the domain would be empty",
            );
        }
        if !(g.prob_hi[d] > g.prob_lo[d]) || !g.prob_lo[d].is_finite() || !g.prob_hi[d].is_finite() {
            return refuse(
                format!("geometry.prob_hi.{d}"),
                "must be finite and greater than prob_lo: the domain would be empty",
            );
        }
    }
    validate_boundaries(deck, dim)?;
    if deck.amr.max_grid_size < 1 {
        return refuse("amr.max_grid_size", "must be at least 1");
    }
    if deck.amr.blocking_factor < 1 {
        return refuse("amr.blocking_factor", "must be at least 1");
    }
    validate_refinement(deck)?;
    let t = &deck.time;
    if !(t.final_time > 0.0 && t.final_time.is_finite()) {
        return refuse("time.final_time", "must be positive and finite");
    }
    if !(t.cfl > 0.0 && t.cfl <= 1.0) {
        return refuse("time.cfl", format!("is {}; it must lie in (0, 1]", t.cfl));
    }
    if let Some(dt) = t.fixed_dt {
        if !(dt > 0.0 && dt.is_finite()) {
            return refuse("time.fixed_dt", "must be positive and finite");
        }
    }
    modules::of(&deck.physics).validate()?;
    validate_initial(deck, dim)?;
    let o = &deck.output;
    if o.plot_every_steps == Some(0) {
        return refuse("output.plot_every_steps", "must be at least 1");
    }
    if o.checkpoint_every_steps == Some(0) {
        return refuse("output.checkpoint_every_steps", "must be at least 1");
    }
    for (field, v) in [
        ("output.checkpoint_every_time", o.checkpoint_every_time),
        ("output.checkpoint_every_seconds", o.checkpoint_every_seconds),
    ] {
        if let Some(v) = v {
            if !(v > 0.0 && v.is_finite()) {
                return refuse(field, "must be positive and finite");
            }
        }
    }
    if o.checkpoint_keep == 0 {
        return refuse("output.checkpoint_keep", "must be at least 1");
    }
    if let Some(dt) = o.plot_every_time {
        if !(dt > 0.0 && dt.is_finite()) {
            return refuse("output.plot_every_time", "must be positive and finite");
        }
    }
    Ok(())
}

fn validate_refinement(deck: &Deck) -> Result<(), Refusal> {
    let a = &deck.amr;
    if a.max_level > 12 {
        return refuse("amr.max_level", "must be at most 12");
    }
    if a.max_level == 0 {
        return Ok(());
    }
    if a.ref_ratio.is_empty() {
        return refuse("amr.ref_ratio", "needs at least one ratio");
    }
    for (n, r) in a.ref_ratio.iter().enumerate() {
        if *r != 2 && *r != 4 {
            return refuse(
                format!("amr.ref_ratio.{n}"),
                format!("is {r}; a refinement ratio is 2 or 4"),
            );
        }
        if a.max_grid_size % a.blocking_factor != 0 || a.max_grid_size < a.blocking_factor.max(*r) {
            return refuse(
                "amr.max_grid_size",
                format!(
                    "must be a multiple of blocking_factor ({}) and at least the refinement ratio",
                    a.blocking_factor
                ),
            );
        }
    }
    if a.regrid_int == 0 {
        return refuse("amr.regrid_int", "must be at least 1");
    }
    if !(a.grid_eff > 0.0 && a.grid_eff <= 1.0) {
        return refuse("amr.grid_eff", "must lie in (0, 1]");
    }
    if a.n_error_buf < 0 || a.n_proper < 1 {
        return refuse(
            "amr.n_proper",
            "n_proper must be at least 1 and n_error_buf not negative",
        );
    }
    if a.criteria.is_empty() {
        return refuse(
            "amr.criteria",
            "is empty, but max_level > 0 needs a refinement criterion",
        );
    }
    let mut names: Vec<&str> = a.criteria.iter().map(|c| c.name.as_str()).collect();
    names.sort();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return refuse("amr.criteria", format!("name `{}` appears twice", w[0]));
    }
    Ok(())
}

fn validate_boundaries(deck: &Deck, dim: usize) -> Result<(), Refusal> {
    for (d, axis) in ["x", "y", "z"].iter().enumerate() {
        let given = deck.axis_boundaries(d);
        match (given, d < dim) {
            (None, true) => return refuse(format!("boundaries.{axis}"), "is missing: the problem has this axis"),
            (Some(_), false) => {
                return refuse(
                    format!("boundaries.{axis}"),
                    "is given but the problem has no such axis",
                )
            }
            (None, false) => {}
            (Some(b), true) => {
                let periodic = |x: &BoundaryDeck| matches!(x, BoundaryDeck::Periodic);
                if periodic(&b.lo) != periodic(&b.hi) {
                    return refuse(
                        format!("boundaries.{axis}"),
                        "Periodic must be set on both faces or neither",
                    );
                }
                for (side, bc) in [("lo", &b.lo), ("hi", &b.hi)] {
                    if let &BoundaryDeck::Pulse {
                        velocity,
                        duration,
                        hold,
                    } = bc
                    {
                        let field = format!("boundaries.{axis}.{side}");
                        if !velocity.is_finite() {
                            return refuse(format!("{field}.velocity"), "must be a finite number");
                        }
                        if !(duration > 0.0 && duration.is_finite()) {
                            return refuse(format!("{field}.duration"), "must be positive");
                        }
                        if !(hold >= 0.0 && hold.is_finite()) {
                            return refuse(format!("{field}.hold"), "must be zero or positive");
                        }
                        if !modules::of(&deck.physics).has_moving_walls() {
                            return refuse(field, "Pulse is not available with this physics module");
                        }
                    }
                    if let BoundaryDeck::Inflow(points) = bc {
                        let field = format!("boundaries.{axis}.{side}");
                        if points.is_empty() {
                            return refuse(field, "Inflow needs at least one timed state");
                        }
                        if !modules::of(&deck.physics).has_inflow() {
                            return refuse(field, "Inflow is not available with this physics module");
                        }
                        for (n, p) in points.iter().enumerate() {
                            if n > 0 && !(p.time > points[n - 1].time) {
                                return refuse(format!("{field}.{n}.time"), "times must increase");
                            }
                            validate_state(deck, dim, &p.state, &format!("{field}.{n}.state"))?;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

fn validate_initial(deck: &Deck, dim: usize) -> Result<(), Refusal> {
    match &deck.initial {
        InitialDeck::Regions { background, regions } => {
            validate_state(deck, dim, background, "initial.background")?;
            for (n, r) in regions.iter().enumerate() {
                let field = format!("initial.regions.{n}");
                validate_state(deck, dim, &r.state, &format!("{field}.state"))?;
                // Image names are absolute once the deck is loaded (`parse_deck`).
                crate::shapes::validate(&r.shape, dim, Path::new(""))
                    .map_err(|e| e.within(&format!("{field}.shape")))?;
            }
        }
        InitialDeck::EntropyWave {
            base,
            amplitude,
            axis,
            wave_numbers,
            ..
        } => {
            validate_state(deck, dim, base, "initial.base")?;
            match (axis, wave_numbers) {
                (Some(_), Some(_)) | (None, None) => {
                    return refuse("initial", "EntropyWave needs one of `axis` and `wave_numbers`");
                }
                (Some(axis), None) if *axis >= dim => {
                    return refuse("initial.axis", format!("must be below {dim}"));
                }
                (None, Some(k)) if k.len() != dim || k.iter().all(|&k| k == 0) => {
                    return refuse("initial.wave_numbers", format!("needs {dim} integers, not all zero"));
                }
                _ => {}
            }
            if !(amplitude.abs() < base.density) {
                return refuse(
                    "initial.amplitude",
                    "must be smaller than the base density, or density turns negative",
                );
            }
        }
        InitialDeck::IsentropicVortex { base, center, strength } => {
            if dim != 2 {
                return refuse("initial", "IsentropicVortex is a 2-D problem");
            }
            let section = modules::of(&deck.physics);
            let Some(gases) = section.gases() else {
                return refuse("initial", "IsentropicVortex is a problem of Euler physics");
            };
            validate_state(deck, dim, base, "initial.base")?;
            let gas = &gases[&base.material];
            if gas.p_inf != 0.0 {
                return refuse(
                    "initial.base.material",
                    "the isentropic vortex is set up for an ideal gas (p_inf = 0)",
                );
            }
            if center.len() != dim || center.iter().any(|c| !c.is_finite()) {
                return refuse("initial.center", format!("needs {dim} finite entries"));
            }
            // The temperature p / rho at the centre, T0 - (gamma - 1) eps^2 e / (8 gamma pi^2).
            let pi = std::f64::consts::PI;
            let drop = (gas.gamma - 1.0) * strength * strength * std::f64::consts::E / (8.0 * gas.gamma * pi * pi);
            let p = base.pressure.expect("an Euler state gives its pressure (validated)");
            if !(strength.is_finite() && drop < p / base.density) {
                return refuse(
                    "initial.strength",
                    format!(
                        "must be finite, and small enough that the core keeps a positive temperature \
                         (it would fall by {drop:.3} from p / rho = {:.3})",
                        p / base.density
                    ),
                );
            }
        }
        InitialDeck::GaussianHotSpot {
            base,
            center,
            width,
            amplitude,
        } => {
            if modules::of(&deck.physics).has_void() {
                return refuse(
                    "initial",
                    "GaussianHotSpot is a problem of one material: with the MultiMaterial module, \
                     place a hot region with Regions",
                );
            }
            validate_state(deck, dim, base, "initial.base")?;
            let Some(t) = base.temperature else {
                return refuse(
                    "initial.base.temperature",
                    "is missing: a hot spot's base state gives its temperature",
                );
            };
            if center.len() != dim || center.iter().any(|c| !c.is_finite()) {
                return refuse("initial.center", format!("needs {dim} finite entries"));
            }
            if !(*width > 0.0 && width.is_finite()) {
                return refuse("initial.width", format!("is {width}; it must be a positive length"));
            }
            if !(amplitude.is_finite() && t + amplitude > 0.0) {
                return refuse(
                    "initial.amplitude",
                    format!("is {amplitude}; it must be finite and leave the centre above 0 K (base {t} K)"),
                );
            }
        }
        InitialDeck::ShearLayer {
            inner,
            outer,
            width,
            thickness,
            ..
        } => {
            if dim != 2 {
                return refuse("initial", "ShearLayer is a 2-D problem");
            }
            validate_state(deck, dim, inner, "initial.inner")?;
            validate_state(deck, dim, outer, "initial.outer")?;
            if inner.material != outer.material {
                return refuse(
                    "initial.outer.material",
                    "the shear layer's smooth profile needs one material",
                );
            }
            if !(*width > 0.0) || !(*thickness > 0.0) {
                return refuse("initial.width", "width and thickness must be positive");
            }
        }
        InitialDeck::PlaneWave {
            base,
            wave_numbers,
            velocity,
        } => {
            validate_state(deck, dim, base, "initial.base")?;
            if wave_numbers.len() != dim || wave_numbers.iter().all(|&k| k == 0) {
                return refuse("initial.wave_numbers", format!("needs {dim} integers, not all zero"));
            }
            if velocity.len() != dim || velocity.iter().any(|v| !v.is_finite()) {
                return refuse("initial.velocity", format!("needs {dim} finite entries"));
            }
        }
        InitialDeck::Perturbed {
            initial,
            amplitude,
            modes,
            max_wave_number,
            ..
        } => {
            if !(*amplitude >= 0.0 && amplitude.is_finite()) {
                return refuse("initial.amplitude", "must be a finite speed, zero or more");
            }
            if *modes == 0 || *max_wave_number < 1 {
                return refuse("initial.modes", "modes and max_wave_number must be at least 1");
            }
            if matches!(**initial, InitialDeck::Perturbed { .. }) {
                return refuse("initial.initial", "perturb a problem once");
            }
            let inner = Deck {
                initial: (**initial).clone(),
                ..deck.clone()
            };
            validate_initial(&inner, dim).map_err(|r| Refusal {
                field: r.field.replacen("initial", "initial.initial", 1),
                ..r
            })?;
        }
    }
    Ok(())
}

fn validate_state(deck: &Deck, dim: usize, s: &StateDeck, field: &str) -> Result<(), Refusal> {
    if s.material == modules::VOID {
        // Void holds no state: its density, velocity and pressure are not read.
        if !modules::of(&deck.physics).has_void() {
            return refuse(format!("{field}.material"), "`void` needs the MultiMaterial module");
        }
        return Ok(());
    }
    if !(s.density > 0.0 && s.density.is_finite()) {
        return refuse(
            format!("{field}.density"),
            format!("is {}; density must be positive", s.density),
        );
    }
    if s.velocity.len() != dim {
        return refuse(
            format!("{field}.velocity"),
            format!("has {} entries; the problem has {dim} axes", s.velocity.len()),
        );
    }
    if s.velocity.iter().any(|v| !v.is_finite()) {
        return refuse(format!("{field}.velocity"), "must be finite");
    }
    match (s.pressure, s.temperature) {
        (Some(_), Some(_)) => {
            return refuse(
                format!("{field}.temperature"),
                "is given with `pressure`: a state gives exactly one of the two",
            )
        }
        (None, None) => {
            return refuse(
                format!("{field}.pressure"),
                "is missing: give `pressure` or `temperature`",
            )
        }
        (None, Some(t)) if !(t > 0.0 && t.is_finite()) => {
            return refuse(
                format!("{field}.temperature"),
                format!("is {t}; a temperature must be positive and finite"),
            )
        }
        _ => {}
    }
    modules::of(&deck.physics).validate_state(s, field)
}

/// Checks that every criterion reads fields and physics criteria the deck's module has
/// (it builds the module, which is cheap, but not the setup); a refusal names the
/// criterion's field path and says why. The deck's other sections must be valid.
pub fn validate_criteria(deck: &Deck) -> Result<(), Refusal> {
    let module = modules::of(&deck.physics).build(deck.dim());
    let fields = module.module().plot_fields();
    let known = module.module().criteria();
    for (index, c) in deck.amr.criteria.iter().enumerate() {
        let error = |reason: String| Refusal {
            field: format!("amr.criteria.{index}.criterion"),
            reason: format!("(`{}`): {reason}", c.name),
        };
        if let Some(f) = c
            .criterion
            .fields()
            .into_iter()
            .find(|f| !fields.iter().any(|x| x == f))
        {
            return Err(error(format!("no field `{f}`; the fields are {}", fields.join(", "))));
        }
        c.criterion.check_dimension(deck.geometry.cells.len()).map_err(error)?;
        if let Some(n) = c.criterion.physics_names().into_iter().find(|n| !known.contains(n)) {
            return Err(error(format!(
                "the physics module has no criterion `{n}`; it has {known:?}"
            )));
        }
    }
    Ok(())
}
