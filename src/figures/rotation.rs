//! Fig. 5C and S1 (angular velocity, flow torque N_z and rotational friction
//! zeta against gamma_b) and Figs. 5D-E (surface velocities and torque density
//! around the rotating cluster).

use super::context::{Context, Finding, write_csv};
use super::drive::state_with_velocity;
use super::error::FigureError;
use super::plot::{Chart, Kind, Series};
use crate::observe::measures::{cell_velocities, cluster_motion};
use crate::physics::mesh::NO_CELL;

/// Fig. 5C and S1.
pub fn fig5c(ctx: &Context) -> Result<Finding, FigureError> {
    let (_, table, _) = ctx.sweep("fig5c_rotation.sweep.ron")?;
    let out = ctx.dir("fig5c")?;
    let mut rows = vec![];
    let mut lines = vec![
        "| gamma_b (per side) | omega | N_z | zeta | N_z / zeta | omega / (N_z / zeta) |".into(),
        "|---|---|---|---|---|---|".into(),
    ];
    for r in 0..table.rows.len() {
        let g = table.number(r, "inner_tension.gamma_b").unwrap_or(f64::NAN);
        let (w, nz, z) = (
            table.number(r, "omega").unwrap_or(f64::NAN),
            table.number(r, "n_z").unwrap_or(f64::NAN),
            table.number(r, "zeta").unwrap_or(f64::NAN),
        );
        rows.push(vec![g, w, nz, z, nz / z]);
        lines.push(format!(
            "| {g} | {w:+.4} | {nz:.4} | {z:.4} | {:.4} | {:.2} |",
            nz / z,
            w / (nz / z)
        ));
    }
    write_csv(
        &out.join("fig5c_s1.csv"),
        &["gamma_b", "omega", "n_z", "zeta", "n_z_over_zeta"],
        &rows,
    )?;
    let col = |k: usize| rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. 5C: angular velocity against gamma_b",
            "gamma_b (per side)",
            "omega (CCW > 0)",
        )
    }
    .with(Series::new("simulation", col(1), Kind::LineMarkers, 0))
    .save(&out.join("fig5c"))?;
    Chart {
        y_from_zero: true,
        ..Chart::new(
            "Fig. S1: flow torque N_z and friction zeta against gamma_b",
            "gamma_b (per side)",
            "N_z, zeta",
        )
    }
    .with(Series::new(
        "N_z (outer surface flow)",
        col(2),
        Kind::LineMarkers,
        1,
    ))
    .with(Series::new(
        "zeta (inner boundaries)",
        col(3),
        Kind::LineMarkers,
        2,
    ))
    .save(&out.join("figS1_nz_zeta"))?;
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r[4], r[1])).collect();
    let hi = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    Chart::new("Fig. S1: omega against N_z / zeta", "N_z / zeta", "omega")
        .with(Series::new("simulation", pts, Kind::Markers, 0))
        .with(Series::new(
            "omega = N_z / zeta",
            vec![(0.0, 0.0), (hi, hi)],
            Kind::Dashed,
            1,
        ))
        .save(&out.join("figS1_omega"))?;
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
        let Some(r) =
            (0..table.rows.len()).find(|&r| table.number(r, "inner_tension.gamma_b") == Some(g))
        else {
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
