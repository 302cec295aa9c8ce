//! Fig. 5C and S1 (angular velocity, flow torque N_z and rotational friction
//! zeta against gamma_b) and Figs. 5D-E (surface velocities and torque density
//! around the rotating cluster).

use super::context::{Context, Finding, write_csv};
use super::drive::state_with_velocity;
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::observe::measures::{cell_velocities, cluster_motion};
use crate::physics::mesh::NO_CELL;

/// The case whose runs Figs. 5D-E show (the paper's remesh lengths).
const PAPER_MESH: &str = "paper mesh";

/// The torque balance of a final state, with the friction integrated
/// exactly along each segment (velocity and position linear between the
/// nodes, as in the dissipation function): the friction torques of the
/// outer surface and of the inner boundaries about the cluster centre, and
/// the rigid rotation rate that gives the inner boundaries' torque.
struct TorqueBalance {
    outer: f64,
    inner: f64,
    omega_inner: f64,
}

fn torque_balance(path: &std::path::Path) -> Result<TorqueBalance, FigureError> {
    let (_, p, vel) = state_with_velocity(path)?;
    let m = cluster_motion(&p, &vel, &cell_velocities(&p, &vel))[0];
    let (mut outer, mut inner, mut inner_moment) = (0.0, 0.0, 0.0);
    for (s, &[a, b]) in p.topo.segments.iter().enumerate() {
        let f = &p.friction[s];
        let eta = 0.5 * (f.eta_par + f.eta_perp);
        let l = p.segs.length[s];
        let (ra, rb) = (p.pos[a as usize] - m.centre, p.pos[b as usize] - m.centre);
        let (va, vb) = (vel[a as usize] - m.velocity, vel[b as usize] - m.velocity);
        let (rm, vm) = (0.5 * (ra + rb), 0.5 * (va + vb));
        let torque = -eta * l * (rm.perp_dot(vm) + (rb - ra).perp_dot(vb - va) / 12.0);
        if p.topo.segment_cells[s][1] == NO_CELL {
            outer += torque;
        } else {
            inner += torque;
            inner_moment += eta * l * (rm.length_squared() + (rb - ra).length_squared() / 12.0);
        }
    }
    Ok(TorqueBalance {
        outer,
        inner,
        omega_inner: -inner / inner_moment,
    })
}

/// Fig. 5C and S1.
pub fn fig5c(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, dir) = ctx.sweep("fig5c_rotation.sweep.ron")?;
    let out = ctx.dir("fig5c")?;
    let mut rows = vec![];
    let mut lines = vec![
        "| mesh | gamma_b (per side) | omega | omega_fit | N_z | zeta | N_z / zeta | omega / (N_z / zeta) | final state: (T_outer + T_inner) / T_outer | omega of the inner boundaries |".into(),
        "|---|---|---|---|---|---|---|---|---|---|".into(),
    ];
    let mut cases: Vec<String> = vec![];
    for r in 0..table.rows.len() {
        let case = table.text(r, "case").unwrap_or("").to_string();
        if !cases.contains(&case) {
            cases.push(case.clone());
        }
        let k = cases.iter().position(|c| *c == case).unwrap_or(0);
        let g = table.number(r, "inner_tension.gamma_b").unwrap_or(f64::NAN);
        let (w, fit, nz, z) = (
            table.number(r, "omega").unwrap_or(f64::NAN),
            table.number(r, "omega_fit").unwrap_or(f64::NAN),
            table.number(r, "n_z").unwrap_or(f64::NAN),
            table.number(r, "zeta").unwrap_or(f64::NAN),
        );
        let b = torque_balance(&dir.join(format!("runs/{r:05}/final.ron")))?;
        rows.push(vec![k as f64, g, w, fit, nz, z, nz / z, b.omega_inner]);
        lines.push(format!(
            "| {case} | {g} | {w:+.4} | {fit:+.4} | {nz:.4} | {z:.4} | {:.4} | {:.2} | {:+.1e} | {:+.4} |",
            nz / z,
            w / (nz / z),
            (b.outer + b.inner) / b.outer,
            b.omega_inner
        ));
    }
    write_csv(
        &out.join("fig5c_s1.csv"),
        &[
            "case",
            "gamma_b",
            "omega",
            "omega_fit",
            "n_z",
            "zeta",
            "n_z_over_zeta",
            "omega_inner",
        ],
        &rows,
    )?;
    let col = |case: usize, k: usize| {
        rows.iter()
            .filter(|r| r[0] == case as f64)
            .map(|r| (r[1], r[k]))
            .collect::<Vec<_>>()
    };
    let mut fig5c = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 5C: angular velocity against gamma_b",
            "gamma_b (per side)",
            "omega (CCW > 0)",
        )
    };
    let mut nz_zeta = Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. S1: flow torque N_z and friction zeta against gamma_b",
            "gamma_b (per side)",
            "N_z, zeta",
        )
    };
    let mut balance = Chart::new("Fig. S1: omega against N_z / zeta", "N_z / zeta", "omega");
    let mut hi: f64 = 0.0;
    for (k, case) in cases.iter().enumerate() {
        fig5c = fig5c.with(Series::new(
            case.clone(),
            col(k, 2),
            Kind::LineMarkers,
            2 * k,
        ));
        nz_zeta = nz_zeta
            .with(Series::new(
                format!("N_z (outer surface flow), {case}"),
                col(k, 4),
                Kind::LineMarkers,
                1 + 2 * k,
            ))
            .with(Series::new(
                format!("zeta (inner boundaries), {case}"),
                col(k, 5),
                Kind::LineMarkers,
                2 + 2 * k,
            ));
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r[0] == k as f64)
            .map(|r| (r[6], r[2]))
            .collect();
        hi = pts.iter().map(|p| p.0.max(p.1)).fold(hi, f64::max);
        balance = balance.with(Series::new(case.clone(), pts, Kind::Markers, 2 * k));
    }
    fig5c.save(&out.join("fig5c"))?;
    nz_zeta.save(&out.join("figS1_nz_zeta"))?;
    balance
        .with(Series::new(
            "omega = N_z / zeta",
            vec![(0.0, 0.0), (hi, hi)],
            Kind::Dashed,
            5,
        ))
        .save(&out.join("figS1_omega"))?;
    lines.push(String::new());
    lines.push("omega is the slope of the cells' centroid angles (as the speed is a centroid slope), omega_fit the window mean of the instantaneous rigid fit of the cell velocities. The friction torques of the outer surface and of the inner boundaries (T_outer, T_inner: integrated exactly along each segment, as the dissipation function does) cancel in every final state, as the force balance demands; N_z and zeta are the paper's midpoint sums. So N_z / zeta is the rotation rate of the inner boundaries (last column, exact), and omega / (N_z / zeta) > 1 says the cells' centroids turn faster than their common boundaries.".into());
    Ok(Finding {
        figure: "Fig. 5C and S1: cluster rotation".into(),
        claim: "The Eq. 13 cluster turns counter-clockwise; omega falls as gamma_b rises; N_z and zeta both fall with gamma_b, N_z faster; omega ~ N_z / zeta.".into(),
        lines,
        files: vec!["fig5c/fig5c_s1.csv".into(), "fig5c/{fig5c,figS1_nz_zeta,figS1_omega}.{svg,png}".into()],
    })
}

/// Figs. 5D and 5E for gamma_b = 0.2 and 1.0 (per side).
pub fn fig5de(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, dir) = ctx.sweep("fig5c_rotation.sweep.ron")?;
    let out = ctx.dir("fig5de")?;
    let mut torque = Chart::new(
        "Fig. 5E: torque density of the surface flow around the cluster",
        "angle around the cluster centre (rad)",
        "-eta ((R - r_c) x (Rdot - rdot_c))_z per unit length",
    );
    let mut lines = vec![];
    let mut rows = vec![];
    for (k, g) in [0.2, 1.0].into_iter().enumerate() {
        let Some(r) = (0..table.rows.len()).find(|&r| {
            table.text(r, "case") == Some(PAPER_MESH)
                && table.number(r, "inner_tension.gamma_b") == Some(g)
        }) else {
            continue;
        };
        let (_, p, vel) = state_with_velocity(&dir.join(format!("runs/{r:05}/final.ron")))?;
        let m = cluster_motion(&p, &vel, &cell_velocities(&p, &vel))[0];
        let mut arrows = Chart {
            equal_aspect: true,
            ..Chart::new(
                &format!("Fig. 5D: surface velocities relative to the centre, gamma_b = {g}"),
                "x",
                "y",
            )
        };
        let mut dens = vec![];
        let (mut nz, mut tangential) = (0.0, 0.0);
        let mut total_len = 0.0;
        let scale = 4.0;
        for s in 0..p.topo.segments.len() {
            let [a, b] = p.topo.segments[s];
            let (pa, pb) = (p.pos[a as usize], p.pos[b as usize]);
            arrows.paths.push((
                if p.topo.is_shared(s) { 7 } else { 0 },
                vec![(pa.x, pa.y), (pb.x, pb.y)],
            ));
            if p.topo.segment_cells[s][1] != NO_CELL {
                continue;
            }
            let rr = p.segs.centre[s] - m.centre;
            let rel = 0.5 * (vel[a as usize] + vel[b as usize]) - m.velocity;
            let l = p.segs.length[s];
            let density = -rr.perp_dot(rel);
            nz += density * l;
            total_len += l;
            tangential += (rel.dot(p.segs.tangent[s]).abs() / rel.length().max(1e-300)) * l;
            let tip = p.segs.centre[s] + scale * rel;
            arrows.paths.push((
                1 + 2 * k,
                vec![(p.segs.centre[s].x, p.segs.centre[s].y), (tip.x, tip.y)],
            ));
            let angle = rr.y.atan2(rr.x);
            dens.push((angle, density));
            rows.push(vec![g, angle, rr.x, rr.y, rel.x, rel.y, density, l]);
        }
        dens.sort_by(|a, b| a.0.total_cmp(&b.0));
        arrows.save(&out.join(format!("fig5d_gb{g}")))?;
        torque = torque.with(Series::new(
            format!("gamma_b = {g}"),
            dens,
            Kind::LineMarkers,
            1 + 2 * k,
        ));
        lines.push(format!(
            "- gamma_b = {g}: N_z = {nz:.4} (sum of the density x length), mean |cos| of the angle between the surface velocity and the surface = {:.3}, instantaneous omega fit of the final state = {:+.4}",
            tangential / total_len,
            m.omega_fit
        ));
    }
    write_csv(
        &out.join("fig5de.csv"),
        &[
            "gamma_b",
            "angle",
            "rx",
            "ry",
            "rel_vx",
            "rel_vy",
            "torque_density",
            "length",
        ],
        &rows,
    )?;
    torque.save(&out.join("fig5e"))?;
    Ok(Finding {
        figure: "Fig. 5D and 5E: surface flow of the rotating cluster".into(),
        claim: "At gamma_b 0.2 the outer surface velocities are closer to tangent and the torque density is larger than at gamma_b 1.0.".into(),
        lines,
        files: vec!["fig5de/fig5d_gb{0.2,1}.{svg,png}".into(), "fig5de/fig5e.{svg,png}".into(), "fig5de/fig5de.csv".into()],
    })
}
