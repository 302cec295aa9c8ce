//! Checks of the scalar values of a scene (coefficients, run settings, remesh
//! lengths, overrides, expectations). Geometry is checked by the builder.

use crate::physics::params::{CellParams, InnerTension, TensionRule, ValueRule};

use super::error::SceneError;
use super::format::{Expectation, FORMAT_VERSION, Scene};

fn check(path: &str, v: f64, rule: ValueRule, example: &str) -> Result<(), SceneError> {
    if rule.admits(v) {
        return Ok(());
    }
    let field = path.rsplit('.').next().unwrap_or(path);
    let what = rule.describe();
    Err(
        SceneError::at(path, format!("`{field}` must be {what}, found {v}"))
            .help(format!("write e.g. `{field}: {example}`")),
    )
}

/// Checks every coefficient of `p`, reporting paths under `prefix` (e.g. `params`).
pub(crate) fn check_params(prefix: &str, p: &CellParams) -> Result<(), SceneError> {
    for c in CellParams::COEFFICIENTS {
        check(
            &format!("{prefix}.{}", c.name),
            (c.get)(p),
            c.valid,
            c.example,
        )?;
    }
    Ok(())
}

/// Checks the values of a tension rule, reporting paths under `prefix`.
pub(crate) fn check_tension(prefix: &str, t: &TensionRule) -> Result<(), SceneError> {
    for (f, v) in t.fields() {
        check(&format!("{prefix}.{}", f.name), v, f.valid, f.example)?;
    }
    Ok(())
}

/// Checks that `name` is one of the scene's kinds.
fn known_kind(scene: &Scene, path: &str, name: &str) -> Result<(), SceneError> {
    if scene.kind_named(name).is_some() {
        return Ok(());
    }
    let known: Vec<String> = scene
        .kinds
        .iter()
        .map(|k| format!("`{}`", k.name))
        .collect();
    let help = if known.is_empty() {
        format!("declare it first: `kinds: [(name: \"{name}\")],`")
    } else {
        format!(
            "write one of {}, or declare `{name}` in `kinds`",
            known.join(", ")
        )
    };
    Err(SceneError::at(path, format!("there is no kind `{name}`")).help(help))
}

/// Checks the kinds (unique names, valid tension rules) and the boundary
/// tensions of their pairs.
fn check_kinds(scene: &Scene) -> Result<(), SceneError> {
    for (i, kind) in scene.kinds.iter().enumerate() {
        if kind.name.trim().is_empty() {
            return Err(
                SceneError::at(format!("kinds[{i}].name"), "a kind needs a name")
                    .help("write e.g. `(name: \"light\")`"),
            );
        }
        if let Some(prev) = scene.kind_named(&kind.name).filter(|&p| p < i) {
            return Err(SceneError::at(
                format!("kinds[{i}].name"),
                format!("kind `{}` is already declared by kinds[{prev}]", kind.name),
            )
            .help("give each kind its own name"));
        }
        if let Some(t) = &kind.tension {
            check_tension(&format!("kinds[{i}].tension"), t)?;
        }
    }
    if scene.kinds.len() >= u16::MAX as usize {
        return Err(SceneError::at(
            "kinds",
            format!(
                "{} kinds are more than this build can tell apart",
                scene.kinds.len()
            ),
        )
        .help(format!("declare fewer than {} kinds", u16::MAX)));
    }
    for (i, b) in scene.boundary_tensions.iter().enumerate() {
        let path = format!("boundary_tensions[{i}]");
        if scene.inner_tension == InnerTension::SumOfRules {
            return Err(SceneError::at(
                path,
                "boundary tensions need a fixed inner-tension convention, but `inner_tension` is SumOfRules",
            )
            .help("write `inner_tension: Total(gamma_b: 0.5),` (or PerSide), or drop `boundary_tensions`"));
        }
        known_kind(scene, &format!("{path}.kinds"), &b.kinds.0)?;
        known_kind(scene, &format!("{path}.kinds"), &b.kinds.1)?;
        check(
            &format!("{path}.gamma_b"),
            b.gamma_b,
            ValueRule::Finite,
            "1.0",
        )?;
        let same = |other: &super::format::BoundaryTension| {
            let (a, c) = (&other.kinds.0, &other.kinds.1);
            (a == &b.kinds.0 && c == &b.kinds.1) || (a == &b.kinds.1 && c == &b.kinds.0)
        };
        if let Some(prev) = scene.boundary_tensions[..i].iter().position(same) {
            return Err(SceneError::at(
                format!("{path}.kinds"),
                format!(
                    "the pair (`{}`, `{}`) already has a tension in boundary_tensions[{prev}]",
                    b.kinds.0, b.kinds.1
                ),
            )
            .help("keep one entry per pair of kinds"));
        }
    }
    Ok(())
}

/// Checks the contact section against itself and the remeshing lengths.
fn check_contact(scene: &Scene) -> Result<(), SceneError> {
    let c = &scene.contact;
    check("contact.range", c.range, ValueRule::NonNegative, "0.1")?;
    check(
        "contact.stiffness",
        c.stiffness,
        ValueRule::NonNegative,
        "5.0",
    )?;
    check(
        "contact.attach_distance",
        c.attach_distance,
        ValueRule::NonNegative,
        "0.1",
    )?;
    check(
        "contact.detach_length",
        c.detach_length,
        ValueRule::NonNegative,
        "0.2",
    )?;
    check(
        "contact.exchange_ratio",
        c.exchange_ratio,
        ValueRule::NonNegative,
        "1.5",
    )?;
    if c.range > 0.0 && c.attach_distance > c.range {
        return Err(SceneError::at(
            "contact.attach_distance",
            format!(
                "attach_distance = {} exceeds range = {}: the surfaces that may attach are found among those within the contact range",
                c.attach_distance, c.range
            ),
        )
        .help(format!(
            "lower attach_distance to at most {} or raise range to at least {}",
            c.range, c.attach_distance
        )));
    }
    if c.exchanges() && c.exchange_ratio <= 1.0 {
        return Err(SceneError::at(
            "contact.exchange_ratio",
            format!(
                "exchange_ratio = {} must be above 1 (or 0, off): the new segment of a neighbour exchange is that many l_short long, and remeshing would collapse a shorter one straight back",
                c.exchange_ratio
            ),
        )
        .help("write e.g. `exchange_ratio: 1.5`, or `exchange_ratio: 0` to switch neighbour exchange off"));
    }
    if let Some(r) = &scene.remesh
        && c.detaches()
        && c.detach_length <= r.l_short
    {
        return Err(SceneError::at(
            "contact.detach_length",
            format!(
                "detach_length = {} must exceed remesh.l_short = {}: a last shared boundary shorter than l_short would be collapsed by remeshing before it could detach",
                c.detach_length, r.l_short
            ),
        )
        .help(format!(
            "raise detach_length above {} (e.g. {:.3}) or write `detach_length: 0` to switch detachment off",
            r.l_short,
            1.5 * r.l_short
        )));
    }
    Ok(())
}

/// Checks everything about `scene` except its geometry and the ids it names.
pub(crate) fn check_values(scene: &Scene) -> Result<(), SceneError> {
    if scene.version != FORMAT_VERSION {
        let message = if scene.version == 0 {
            "the scene has no `version` (or version 0)".to_string()
        } else {
            format!(
                "scene format version {} is not supported; this build reads version {FORMAT_VERSION}",
                scene.version
            )
        };
        return Err(SceneError::at("version", message).help(format!(
            "write `version: {FORMAT_VERSION},` as the first field"
        )));
    }
    check_params("params", &scene.params)?;
    check_tension("tension", &scene.tension)?;
    check("polarity", scene.polarity, ValueRule::Finite, "0.0")?;
    match scene.inner_tension {
        InnerTension::SumOfRules => {}
        InnerTension::Total { gamma_b } | InnerTension::PerSide { gamma_b } => {
            check("inner_tension.gamma_b", gamma_b, ValueRule::Finite, "0.5")?;
        }
    }
    if let Some(w) = &scene.walls {
        check("walls.d", w.d, ValueRule::Positive, "0.7")?;
        check("walls.w", w.w, ValueRule::NonNegative, "1.0")?;
    }
    check_contact(scene)?;
    check_kinds(scene)?;
    if let Some(r) = &scene.remesh {
        check("remesh.l_short", r.l_short, ValueRule::Positive, "0.12")?;
        check("remesh.l_long", r.l_long, ValueRule::Positive, "0.31")?;
        if r.l_short >= r.l_long {
            return Err(SceneError::at(
                "remesh.l_short",
                format!(
                    "l_short = {} must be smaller than l_long = {}",
                    r.l_short, r.l_long
                ),
            )
            .help("write e.g. `l_long: 0.31, l_short: 0.12`"));
        }
        if r.l_long <= 2.0 * r.l_short {
            return Err(SceneError::at(
                "remesh.l_long",
                format!(
                    "l_long = {} must be more than 2 l_short = {}: a segment just longer than l_long is split into two halves shorter than l_short, which would be merged straight back",
                    r.l_long,
                    2.0 * r.l_short
                ),
            )
            .help(format!(
                "raise l_long above {} or lower l_short below {}",
                2.0 * r.l_short,
                r.l_long / 2.0
            )));
        }
    }
    check(
        "integrator.dt",
        scene.integrator.dt,
        ValueRule::Positive,
        "1e-4",
    )?;
    if let Some(tol) = scene.integrator.tolerance {
        check("integrator.tolerance", tol, ValueRule::Positive, "1e-4")?;
    }
    if let Some(acc) = scene.integrator.accuracy {
        super::accuracy::validate(&scene.integrator, acc)?;
    }
    let run = &scene.run;
    check("run.start_time", run.start_time, ValueRule::Finite, "0.0")?;
    check("run.t_end", run.t_end, ValueRule::NonNegative, "10.0")?;
    if run.t_end < run.start_time {
        return Err(SceneError::at(
            "run.t_end",
            format!(
                "t_end = {} is before start_time = {}; t_end is the time the run stops, on the same clock",
                run.t_end, run.start_time
            ),
        )
        .help(format!("write a t_end >= {}", run.start_time)));
    }
    check(
        "run.sample_interval",
        run.sample_interval,
        ValueRule::Positive,
        "0.1",
    )?;
    if let Some(r) = &scene.resume {
        check("resume.dt", r.dt, ValueRule::Positive, "1e-4")?;
        check(
            "resume.clock_carry",
            r.clock_carry,
            ValueRule::Finite,
            "0.0",
        )?;
        check(
            "resume.next_sample",
            r.next_sample,
            ValueRule::Finite,
            "0.1",
        )?;
    }
    let span = run.t_end - run.start_time;
    let dt = scene.first_dt();
    // A step is taken while t < t_end - dt / 2. (A continued run with less
    // than half its step left had finished: its final state is valid.)
    if span > 0.0 && dt >= 2.0 * span && scene.resume.is_none() {
        return Err(SceneError::at(
            "integrator.dt",
            format!(
                "dt = {dt:e} is at least twice the run's length ({span:e} from start_time to t_end): the run would take no step"
            ),
        )
        .help(format!(
            "write a dt below {span:e} (e.g. 1e-4), or t_end = start_time to write only the initial state"
        )));
    }
    if let Some(m) = run.measure_from {
        check("run.measure_from", m, ValueRule::Finite, "5.0")?;
        if m < run.start_time || m > run.t_end {
            return Err(SceneError::at(
                "run.measure_from",
                format!(
                    "measure_from = {m} lies outside the run [{}, {}]",
                    run.start_time, run.t_end
                ),
            )
            .help("write a time between start_time and t_end, or `None` for half way"));
        }
    }
    for (i, o) in scene.cells.iter().enumerate() {
        for (c, v) in o.coefficient_overrides() {
            check(&format!("cells[{i}].{}", c.name), v, c.valid, c.example)?;
        }
        if let Some(t) = &o.tension {
            check_tension(&format!("cells[{i}].tension"), t)?;
        }
        if let Some(name) = &o.kind {
            known_kind(scene, &format!("cells[{i}].kind"), name)?;
        }
        if let Some(phi) = o.polarity {
            check(
                &format!("cells[{i}].polarity"),
                phi,
                ValueRule::Finite,
                "0.0",
            )?;
        }
    }
    for (i, e) in scene.expectations.iter().enumerate() {
        let path = |f: &str| format!("expectations[{i}].{f}");
        match *e {
            Expectation::Speed { min, max, .. }
            | Expectation::VelocityX { min, max, .. }
            | Expectation::AngularVelocity { min, max } => {
                if min.is_nan() {
                    return Err(SceneError::at(path("min"), "`min` is NaN")
                        .help("write a number, or leave `min` out for no lower bound"));
                }
                if max.is_nan() {
                    return Err(SceneError::at(path("max"), "`max` is NaN")
                        .help("write a number, or leave `max` out for no upper bound"));
                }
                if min > max {
                    return Err(SceneError::at(
                        path("min"),
                        format!("min = {min} is larger than max = {max}"),
                    )
                    .help("swap min and max"));
                }
            }
            Expectation::Analytic { tolerance, .. } => {
                check(&path("tolerance"), tolerance, ValueRule::Positive, "0.05")?;
            }
            Expectation::MatchesRecord {
                tolerance,
                ref quantities,
                ref exclude,
                until,
                ..
            } => {
                check(&path("tolerance"), tolerance, ValueRule::Positive, "1e-6")?;
                let names = crate::run::record::quantity_names();
                let known = |q: &str, at: String| {
                    if names.contains(&q) {
                        Ok(())
                    } else {
                        Err(SceneError::at(at, format!("unknown record quantity `{q}`"))
                            .help(format!("use one of {}", names.join(", "))))
                    }
                };
                for (k, (q, tol)) in quantities.iter().enumerate() {
                    known(q, path(&format!("quantities[{k}]")))?;
                    check(
                        &path(&format!("quantities[{k}]")),
                        *tol,
                        ValueRule::Positive,
                        "1e-3",
                    )?;
                }
                for (k, q) in exclude.iter().enumerate() {
                    known(q, path(&format!("exclude[{k}]")))?;
                }
                if let Some(u) = until
                    && u.is_nan()
                {
                    return Err(SceneError::at(path("until"), "`until` is NaN")
                        .help("write a time, or leave `until` out to compare the whole run"));
                }
            }
            Expectation::SegmentLengths => {
                if scene.remesh.is_none() {
                    return Err(SceneError::at(
                        format!("expectations[{i}]"),
                        "SegmentLengths needs remeshing, but `remesh` is None",
                    )
                    .help("add `remesh: Some((l_long: 0.31, l_short: 0.12)),` or drop this expectation"));
                }
            }
            Expectation::Rearranges { min } => {
                if min == 0 {
                    return Err(SceneError::at(
                        path("min"),
                        "Rearranges(min: 0) always holds",
                    )
                    .help("give the fewest neighbour exchanges expected, e.g. `Rearranges(min: 1)`"));
                }
            }
            Expectation::Sorts { min_drop } => {
                if !(min_drop > 0.0 && min_drop < 1.0) {
                    return Err(SceneError::at(
                        path("min_drop"),
                        format!("`min_drop` must lie in (0, 1), found {min_drop}"),
                    )
                    .help("write e.g. `Sorts(min_drop: 0.3)` for a fall of at least 30 %"));
                }
                if scene.kinds.is_empty() {
                    return Err(SceneError::at(
                        format!("expectations[{i}]"),
                        "Sorts needs cells of more than one kind, but the scene declares no `kinds`",
                    )
                    .help("declare `kinds` and give cells a `kind`, or drop this expectation"));
                }
            }
            Expectation::StaysAttached
            | Expectation::EndsAttached
            | Expectation::EndsApart
            | Expectation::Attaches
            | Expectation::Detaches => {}
        }
    }
    Ok(())
}
