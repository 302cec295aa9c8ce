//! One test per kind of scene error: each asserts the file:line:col, the dotted
//! path and a hint.

use cellflow::scene::*;

/// A scene whose line 3 is `field_line` (lines 1-2 are `(` and `version: 1,`).
fn with_line(field_line: &str) -> String {
    format!("(\n    version: 1,\n{field_line}\n)\n")
}

/// Parses `src`, expects an error at line:col on `path`, with a hint containing `hint`.
fn expect(src: &str, line: usize, col: usize, path: &str, hint: &str) -> SceneError {
    let e = parse(src, "t.ron").expect_err("the scene should be rejected");
    let shown = e.to_string();
    let head = format!("t.ron:{line}:{col}: error at `{path}`: ");
    assert!(
        shown.starts_with(&head),
        "expected `{head}...`, got:\n{shown}"
    );
    assert!(shown.contains("\n  help: "), "no hint in:\n{shown}");
    assert!(shown.contains(hint), "hint `{hint}` missing in:\n{shown}");
    e
}

/// Column (1-based) of `needle` in line 3 of `with_line(line)`.
fn col(line: &str, needle: &str) -> usize {
    line.find(needle).expect("needle in line") + 1
}

fn check_field(line: &str, needle: &str, path: &str, hint: &str) -> SceneError {
    expect(&with_line(line), 3, col(line, needle), path, hint)
}

#[test]
fn unsupported_version() {
    expect("(\n  version: 2,\n)", 2, 3, "version", "version: 1");
}

#[test]
fn missing_version_points_at_the_scene() {
    expect("(\n  name: \"x\",\n)", 1, 1, "version", "version: 1");
}

#[test]
fn unknown_field_lists_allowed_names() {
    let l = "    params: (mu: 0.1, muu: 0.2),";
    let e = check_field(
        l,
        "muu",
        "params.muu",
        "eta_par, eta_perp, mu, k, a0, kp, l0, kappa",
    );
    assert!(e.message.contains("unknown field `muu`"));
    check_field("    wals: None,", "wals", "wals", "walls");
    let l = "    geometry: Circle(radius: 1.0, segment_length: 0.2, centre: (0.0, 0.0)),";
    check_field(
        l,
        "centre",
        "geometry.centre",
        "radius, segment_length, center",
    );
}

#[test]
fn unknown_variant_lists_variants() {
    let l = "    tension: Polr(gamma0: 1.0, a: 0.1),";
    check_field(
        l,
        "Polr",
        "tension",
        "Constant, Polar, Rotational, LinearGradient, ArcGradient, Aligning",
    );
}

#[test]
fn wrong_type_and_missing_field() {
    check_field(
        "    params: (mu: \"fast\"),",
        "\"fast\"",
        "params.mu",
        "number",
    );
    let l = "    tension: Polar(gamma0: 1.0),";
    let e = check_field(l, ")", "tension", "a: ");
    assert!(e.message.contains("missing field `a`"));
    check_field(
        "    geometry: Polygon(n: 4.5, radius: 1.0),",
        ".5",
        "geometry.n",
        "whole number",
    );
}

#[test]
fn syntax_error_missing_comma() {
    check_field("    params: (mu: 0.1 k: 1.0),", "k:", "params", "`,`");
}

#[test]
fn negative_and_non_finite_coefficients() {
    check_field("    params: (mu: -0.1),", "mu", "params.mu", "mu: ");
    check_field("    params: (k: NaN),", "k:", "params.k", "k: ");
    check_field(
        "    params: (eta_par: 0.0),",
        "eta_par",
        "params.eta_par",
        "eta_par: 1.0",
    );
    check_field(
        "    params: (kappa: inf),",
        "kappa",
        "params.kappa",
        "kappa: ",
    );
    check_field("    params: (a0: -3.0),", "a0", "params.a0", "a0: ");
}

#[test]
fn tension_values() {
    check_field(
        "    tension: Constant(gamma: inf),",
        "gamma",
        "tension.gamma",
        "gamma: ",
    );
    let l = "    tension: Aligning(gamma0: 1.0, a: 0.1, tau: 0.0, noise: 0.0),";
    check_field(l, "tau", "tension.tau", "tau: 1.0");
    let l = "    tension: Aligning(gamma0: 1.0, a: 0.1, tau: 1.0, noise: -1.0),";
    check_field(l, "noise", "tension.noise", "noise: ");
    let l = "    inner_tension: PerSide(gamma_b: NaN),";
    check_field(l, "gamma_b", "inner_tension.gamma_b", "gamma_b: ");
    check_field("    polarity: inf,", "polarity", "polarity", "polarity: ");
}

#[test]
fn integrator_and_run_settings() {
    check_field(
        "    integrator: (dt: 0.0),",
        "dt",
        "integrator.dt",
        "dt: 1e-4",
    );
    check_field("    run: (t_end: -1.0),", "t_end", "run.t_end", "t_end: ");
    check_field(
        "    run: (sample_interval: 0.0),",
        "sample_interval",
        "run.sample_interval",
        "0.1",
    );
    let l = "    run: (t_end: 5.0, measure_from: 6.0),";
    check_field(
        l,
        "measure_from",
        "run.measure_from",
        "between start_time and t_end",
    );
    let l = "    run: (start_time: 10.0, t_end: 5.0),";
    check_field(l, "t_end", "run.t_end", "t_end >= 10");
}

#[test]
fn walls() {
    check_field("    walls: Some((d: 0.0)),", "d:", "walls.d", "d: 0.7");
    check_field("    walls: (d: 0.7, w: -1.0),", "w:", "walls.w", "w: ");
}

#[test]
fn remesh_lengths() {
    let l = "    remesh: Some((l_long: 0.31, l_short: 0.0)),";
    check_field(l, "l_short", "remesh.l_short", "l_short: ");
    let l = "    remesh: Some((l_long: 0.1, l_short: 0.12)),";
    check_field(
        l,
        "l_short",
        "remesh.l_short",
        "l_long: 0.31, l_short: 0.12",
    );
    let l = "    remesh: Some((l_long: 0.2, l_short: 0.12)),";
    let e = check_field(l, "l_long", "remesh.l_long", "raise l_long above 0.24");
    assert!(e.message.contains("two halves shorter than l_short"), "{e}");
}

fn explicit(cells: &str) -> String {
    format!(
        "(\n    version: 1,\n    geometry: Explicit(\n        nodes: [(0, 0.0, 0.0), (1, 1.0, 0.0), (2, 1.0, 1.0), (3, 0.0, 1.0), (4, 2.0, 0.0), (5, 2.0, 1.0)],\n        cells: [\n{cells}\n        ],\n    ),\n)\n"
    )
}

/// Checks an error in the cells list, whose first line is line 6.
fn check_cells(cells: &str, row: usize, needle: &str, path: &str, hint: &str) -> SceneError {
    let line = cells.lines().nth(row).expect("row");
    expect(&explicit(cells), 6 + row, col(line, needle), path, hint)
}

const OK_SECOND: &str = "            (id: 1, nodes: [1, 4, 5, 2]),";

#[test]
fn ring_with_too_few_nodes() {
    let cells = format!("            (id: 0, nodes: [0, 1]),\n{OK_SECOND}");
    let src = explicit(&cells).replace(", (3, 0.0, 1.0)", "");
    let e = parse(&src, "t.ron").unwrap_err().to_string();
    assert!(
        e.starts_with("t.ron:6:21: error at `geometry.cells[0].nodes`"),
        "{e}"
    );
    assert!(e.contains("at least 3"), "{e}");
}

#[test]
fn ring_with_unknown_node() {
    let cells = format!("            (id: 0, nodes: [0, 1, 2, 9]),\n{OK_SECOND}");
    check_cells(
        &cells,
        0,
        "9]",
        "geometry.cells[0].nodes[3]",
        "add `(9, x, y)` to `nodes`",
    );
}

#[test]
fn ring_with_repeated_node() {
    let cells = format!("            (id: 0, nodes: [0, 1, 2, 1, 3]),\n{OK_SECOND}");
    check_cells(
        &cells,
        0,
        "1, 3]",
        "geometry.cells[0].nodes[3]",
        "list each node once",
    );
}

#[test]
fn clockwise_ring_suggests_reversing() {
    let cells = format!("            (id: 0, nodes: [3, 2, 1, 0]),\n{OK_SECOND}");
    check_cells(
        &cells,
        0,
        "nodes",
        "geometry.cells[0].nodes",
        "list the nodes counter-clockwise, e.g. reverse the list: [0, 1, 2, 3]",
    );
}

#[test]
fn self_intersecting_ring() {
    let cells = format!("            (id: 0, nodes: [0, 2, 1, 3]),\n{OK_SECOND}");
    let e = check_cells(
        &cells,
        0,
        "nodes",
        "geometry.cells[0].nodes",
        "counter-clockwise",
    );
    assert!(e.message.contains("crosses itself"), "{e}");
}

#[test]
fn zero_area_ring() {
    let src = "(\n    version: 1,\n    geometry: Explicit(\n        nodes: [(0, 0.0, 0.0), (1, 1.0, 0.0), (2, 2.0, 0.0)],\n        cells: [(id: 0, nodes: [0, 1, 2])],\n    ),\n)";
    let e = expect(src, 5, 25, "geometry.cells[0].nodes", "collinear");
    assert!(e.message.contains("zero area"));
}

#[test]
fn two_cells_traversing_a_pair_the_same_way() {
    let src = "(\n    version: 1,\n    geometry: Explicit(\n        nodes: [(0, 0.0, 0.0), (1, 1.0, 0.0), (2, 1.0, 1.0), (3, 0.0, 1.0), (4, 0.5, -1.0)],\n        cells: [(id: 0, nodes: [0, 1, 2, 3]), (id: 1, nodes: [4, 1, 0])],\n    ),\n)";
    // A triangle below the square runs 1 -> 0, opposite to the square: fine.
    parse(src, "t.ron").unwrap();
    let src = "(\n    version: 1,\n    geometry: Explicit(\n        nodes: [(0, 0.0, 0.0), (1, 1.0, 0.0), (2, 1.0, 1.0), (3, 0.0, 1.0), (4, 0.5, 0.5)],\n        cells: [(id: 0, nodes: [0, 1, 2, 3]), (id: 1, nodes: [0, 1, 4])],\n    ),\n)";
    // Cell 1 (0 1 4) is CCW and also runs 0 -> 1, like cell 0.
    expect(
        src,
        5,
        63,
        "geometry.cells[1].nodes[0]",
        "opposite directions",
    );
}

/// A scene of two cells, 10 and 20: the nodes `(id, x, y)` on line 4 and
/// the two rings on line 5 (returned with the scene).
fn two_cells(nodes: &[(u32, f64, f64)], first: &str, second: &str) -> (String, String) {
    let nodes: Vec<String> = nodes
        .iter()
        .map(|(id, x, y)| format!("({id}, {x:?}, {y:?})"))
        .collect();
    let cells =
        format!("        cells: [(id: 10, nodes: [{first}]), (id: 20, nodes: [{second}])],");
    let src = format!(
        "(\n    version: 1,\n    geometry: Explicit(\n        nodes: [{}],\n{cells}\n    ),\n)\n",
        nodes.join(", ")
    );
    (src, cells)
}

/// Nodes `first..first + 4` at the corners of the square of side `side` at
/// `(x, y)`, counter-clockwise.
fn square(first: u32, x: f64, y: f64, side: f64) -> Vec<(u32, f64, f64)> {
    [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        .iter()
        .zip(first..)
        .map(|(&(u, v), id)| (id, x + side * u, y + side * v))
        .collect()
}

const OVERLAP_HINT: &str = "move the cells apart, or let them share the boundary: list the common nodes in both rings, in opposite directions";

#[test]
fn crossing_cells_are_refused_naming_both() {
    let nodes = [square(0, 0.0, 0.0, 1.0), square(4, 0.5, 0.5, 1.0)].concat();
    let (src, cells) = two_cells(&nodes, "0, 1, 2, 3", "4, 5, 6, 7");
    let e = parse(&src, "t.ron").expect_err("the squares cross");
    // Either crossing may be the one reported; the error points at the
    // segment's first node in the second cell.
    let (what, k, needle) = if e.message.contains("segment 4-5") {
        (
            "segment 4-5 of cell 20 crosses segment 1-2 of cell 10",
            0,
            "4, 5",
        )
    } else {
        (
            "segment 7-4 of cell 20 crosses segment 2-3 of cell 10",
            3,
            "7]",
        )
    };
    assert_eq!(e.message, format!("cells 10 and 20 overlap: {what}"));
    let path = format!("geometry.cells[1].nodes[{k}]");
    expect(&src, 5, col(&cells, needle), &path, OVERLAP_HINT);
}

#[test]
fn a_cell_inside_another_is_refused() {
    let nodes = [square(0, 0.0, 0.0, 3.0), square(4, 1.0, 1.0, 1.0)].concat();
    let (src, cells) = two_cells(&nodes, "0, 1, 2, 3", "4, 5, 6, 7");
    let e = expect(
        &src,
        5,
        col(&cells, "4, 5"),
        "geometry.cells[1].nodes[0]",
        OVERLAP_HINT,
    );
    assert_eq!(
        e.message,
        "cells 10 and 20 overlap: node 4 of cell 20 lies inside cell 10"
    );
}

#[test]
fn cells_running_along_each_other_without_a_shared_node_are_refused() {
    // Offset by half a side along x: no segments cross at interior points and
    // every node is on the other cell's boundary or outside it.
    let nodes = [square(0, 0.0, 0.0, 1.0), square(4, 0.5, 0.0, 1.0)].concat();
    let (src, cells) = two_cells(&nodes, "0, 1, 2, 3", "4, 5, 6, 7");
    let e = expect(
        &src,
        5,
        col(&cells, "1, 2, 3"),
        "geometry.cells[0].nodes[1]",
        OVERLAP_HINT,
    );
    assert_eq!(
        e.message,
        "cells 10 and 20 overlap: segment 1-2 of cell 10 runs through the inside of cell 20"
    );
}

#[test]
fn cells_sharing_a_boundary_touching_or_apart_are_accepted() {
    // Sharing the edge 1-2, listed 1, 2 in one ring and 2, 1 in the other.
    let mut nodes = square(0, 0.0, 0.0, 1.0);
    nodes.extend([(4, 2.0, 0.0), (5, 2.0, 1.0)]);
    parse(&two_cells(&nodes, "0, 1, 2, 3", "1, 4, 5, 2").0, "t.ron").unwrap();
    // Touching at the corner node 2 only.
    let mut nodes = square(0, 0.0, 0.0, 1.0);
    nodes.extend([(4, 2.0, 1.0), (5, 2.0, 2.0), (6, 1.0, 2.0)]);
    parse(&two_cells(&nodes, "0, 1, 2, 3", "2, 4, 5, 6").0, "t.ron").unwrap();
    // Apart.
    let nodes = [square(0, 0.0, 0.0, 1.0), square(4, 3.0, 0.0, 1.0)].concat();
    parse(&two_cells(&nodes, "0, 1, 2, 3", "4, 5, 6, 7").0, "t.ron").unwrap();
}

#[test]
fn duplicate_ids() {
    let cells =
        "            (id: 0, nodes: [0, 1, 2, 3]),\n            (id: 0, nodes: [1, 4, 5, 2]),";
    check_cells(cells, 1, "id", "geometry.cells[1].id", "its own id");
    let src = explicit(&format!(
        "            (id: 0, nodes: [0, 1, 2, 3]),\n{OK_SECOND}"
    ))
    .replace("(5, 2.0, 1.0)", "(4, 2.0, 1.0)");
    let e = parse(&src, "t.ron").unwrap_err().to_string();
    assert!(
        e.starts_with("t.ron:4:92: error at `geometry.nodes[5]`"),
        "{e}"
    );
    assert!(e.contains("help: give every node its own id"), "{e}");
}

#[test]
fn unused_node() {
    let src = explicit("            (id: 0, nodes: [0, 1, 2, 3]),");
    let e = parse(&src, "t.ron").unwrap_err().to_string();
    assert!(
        e.starts_with("t.ron:4:77: error at `geometry.nodes[4]`"),
        "{e}"
    );
    assert!(e.contains("help: remove it"), "{e}");
}

#[test]
fn overrides_must_name_existing_cells() {
    let src = "(\n    version: 1,\n    geometry: Cluster(cells: 2, segment_length: 0.2),\n    cells: [(id: 0, mu: 0.1), (id: 5, mu: 0.2)],\n)";
    expect(src, 4, 32, "cells[1].id", "cell ids in this scene: 0, 1");
    let src = "(\n    version: 1,\n    geometry: Cluster(cells: 2, segment_length: 0.2),\n    cells: [(id: 0, mu: 0.1), (id: 0, mu: 0.2)],\n)";
    expect(src, 4, 32, "cells[1].id", "merge");
    let src = "(\n    version: 1,\n    geometry: Cluster(cells: 2, segment_length: 0.2),\n    cells: [(id: 0, mu: -0.1)],\n)";
    expect(src, 4, 21, "cells[0].mu", "mu: ");
    let src = "(\n    version: 1,\n    cells: [(id: 0, tension: Polar(gamma0: 1.0, a: NaN))],\n)";
    expect(src, 3, 49, "cells[0].tension.a", "a: ");
}

#[test]
fn generator_values() {
    check_field(
        "    geometry: Polygon(n: 2, radius: 1.0),",
        "n:",
        "geometry.n",
        "n: 3",
    );
    let l = "    geometry: Circle(radius: 1.0, segment_length: 0.0),";
    check_field(
        l,
        "segment_length",
        "geometry.segment_length",
        "segment_length",
    );
    let l = "    geometry: Circle(radius: 1.0, segment_length: 5.0),";
    let e = check_field(l, "segment_length", "geometry.segment_length", "below 2.09");
    assert!(e.message.contains("at least 3"));
    let l = "    geometry: Circle(radius: -1.0, segment_length: 0.2),";
    check_field(l, "radius", "geometry.radius", "radius");
    let l = "    geometry: Cluster(cells: 4, segment_length: 3.0),";
    check_field(l, "segment_length", "geometry.segment_length", "below 2.0");
    let l = "    geometry: Cluster(cells: 0, segment_length: 0.2),";
    check_field(l, "cells", "geometry.cells", "cells: 1");
    let l = "    geometry: Cluster(cells: 4, segment_length: 0.2, layout: Rings(inner: 4)),";
    check_field(l, "inner", "geometry.layout.inner", "between 1 and 2");
    let l = "    geometry: Ellipse(semi_x: 1.0, semi_y: 0.0, segment_length: 0.2),";
    check_field(l, "semi_y", "geometry.semi_y", "semi_y");
    let l = "    geometry: Stadium(half_length: -1.0, radius: 0.7, segment_length: 0.2),";
    check_field(l, "half_length", "geometry.half_length", "half_length: 0.0");
}

#[test]
fn expectations() {
    let l = "    expectations: [StaysAttached, Speed(min: 2.0, max: 1.0)],";
    check_field(l, "min", "expectations[1].min", "swap");
    let l = "    expectations: [VelocityX(cell: Some(3), min: 0.0)],";
    check_field(
        l,
        "cell:",
        "expectations[0].cell",
        "`None` for the whole cluster",
    );
    let l = "    expectations: [Analytic(reference: Eq5, tolerance: 0.0)],";
    check_field(
        l,
        "tolerance",
        "expectations[0].tolerance",
        "tolerance: 0.05",
    );
    let l = "    expectations: [SegmentLengths],";
    check_field(l, "SegmentLengths", "expectations[0]", "remesh: Some(");
    let l = "    expectations: [Analytic(reference: Eq7, tolerance: 0.1)],";
    check_field(
        l,
        "Eq7",
        "expectations[0].reference",
        "ShrinkingCircle, Eq5, Eq6",
    );
}

#[test]
fn load_reports_missing_files() {
    let e = load(std::path::Path::new("/nonexistent/x.ron"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("/nonexistent/x.ron: error: cannot read"),
        "{e}"
    );
    assert!(e.contains("help:"));
}

#[test]
fn set_rejects_unknown_paths_with_the_keys() {
    let mut s = default_scene();
    let before = s.clone();
    let e = s.set("params.muu", "1").unwrap_err().to_string();
    assert!(e.starts_with("--set: error at `params.muu`"), "{e}");
    assert!(
        e.contains("eta_par, eta_perp, mu, k, a0, kp, l0, kappa"),
        "{e}"
    );
    let e = s.set("tension.b", "1").unwrap_err().to_string();
    assert!(e.contains("gamma0") && e.contains(", a"), "{e}");
    let e = s.set("nope.x", "1").unwrap_err().to_string();
    assert!(
        e.contains("keys available in the scene:") && e.contains("integrator"),
        "{e}"
    );
    let e = s.set("params.mu", "fast").unwrap_err().to_string();
    assert!(e.contains("`fast` is not a number"), "{e}");
    let e = s.set("geometry.cells", "2.5").unwrap_err().to_string();
    assert!(e.contains("whole number"), "{e}");
    let e = s.set("params", "1").unwrap_err().to_string();
    assert!(e.contains("group of values") && e.contains("mu"), "{e}");
    let e = s.set("cells[0].mu", "1").unwrap_err().to_string();
    assert!(e.contains("empty"), "{e}");
    let e = s.set("walls.x", "1").unwrap_err().to_string();
    assert!(e.contains("walls") && e.contains("help:"), "{e}");
    let e = s.set("params..mu", "1").unwrap_err().to_string();
    assert!(e.contains("help:"), "{e}");
    let mut va = parse(
        "(version: 1, geometry: Cluster(cells: 2, segment_length: 0.2), cells: [(id: 1)])",
        "v",
    )
    .unwrap();
    let e = va.set("cells[0].polarityy", "1").unwrap_err().to_string();
    assert!(e.contains("polarity") && e.contains("eta_par"), "{e}");
    assert_eq!(s, before, "a failed set must not change the scene");
    // Set does not validate; validate afterwards reports the value.
    s.set("params.mu", "-1").unwrap();
    let e = s.validate().unwrap_err();
    assert_eq!(e.path, "params.mu");
}

#[test]
fn garbage_is_an_error_not_a_panic() {
    for src in [
        String::new(),
        "(".repeat(10_000),
        "(version: 1, geometry: Explicit(nodes: [], cells: []))".to_string(),
        "(version: 1, geometry: Cluster(cells: 4294967295, segment_length: 1e-300))".to_string(),
        "(version: 1, geometry: Polygon(n: 4294967295, radius: 1.0))".to_string(),
        "(version: 1, geometry: Circle(radius: 1e300, segment_length: 1e-300))".to_string(),
        "(version: 1, geometry: Ellipse(semi_x: 1.0, semi_y: inf, segment_length: 0.1))"
            .to_string(),
        "(version: 1, geometry: Stadium(half_length: 0.0, radius: 1.0, segment_length: 0.2))"
            .to_string(),
        "(version: 1, remesh: Some((l_long: NaN, l_short: 0.1)))".to_string(),
        "\u{feff}(version: 1)".to_string(),
    ] {
        let _ = parse(&src, "g.ron").map(|s| s.build());
    }
    // A stadium with no straight part is a valid circle.
    let s = parse(
        "(version: 1, geometry: Stadium(half_length: 0.0, radius: 1.0, segment_length: 0.2))",
        "g.ron",
    )
    .unwrap();
    assert!(s.build().unwrap().cell_area(0) > 3.0);
}
