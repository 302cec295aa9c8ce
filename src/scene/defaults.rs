//! The built-in default scene.

use crate::physics::params::{CellParams, Contact, InnerTension, TensionRule};

use super::format::{
    Expectation, FORMAT_VERSION, Geometry, Integrator, Layout, Remesh, RunSettings, Scene,
};

/// The built-in default: a small migrating cluster of four cells (quadrants of a
/// disc), with the Fig. 4 parameters of docs/model.md section 7 (mu 0, polar rule
/// gamma0 1 a 0.1, K 100, remesh 0.6/0.08) and inner boundaries of total tension
/// gamma_b 0.5, run to t = 5; its four-way centre is kept (no neighbour exchange).
pub fn default_scene() -> Scene {
    Scene {
        version: FORMAT_VERSION,
        name: "default_cluster".to_string(),
        description:
            "Four adhering cells (disc quadrants) migrating along +x with the Fig. 4 parameters"
                .to_string(),
        params: CellParams {
            k: 100.0,
            ..CellParams::default()
        },
        tension: TensionRule::Polar {
            gamma0: 1.0,
            a: 0.1,
        },
        polarity: 0.0,
        inner_tension: InnerTension::Total { gamma_b: 0.5 },
        walls: None,
        // The drawn centre is a four-way junction, kept as in the paper's
        // Fig. 4 (scenes/fig4_cluster_n4.ron says why).
        contact: Contact {
            exchange_ratio: 0.0,
            ..Contact::default()
        },
        remesh: Some(Remesh {
            l_long: 0.6,
            l_short: 0.08,
        }),
        integrator: Integrator::default(),
        run: RunSettings {
            t_end: 5.0,
            ..RunSettings::default()
        },
        seed: 0,
        geometry: Geometry::Cluster {
            cells: 4,
            segment_length: 0.2,
            center: (0.0, 0.0),
            rotation: 0.0,
            layout: Layout::Sectors,
        },
        cells: Vec::new(),
        kinds: Vec::new(),
        boundary_tensions: Vec::new(),
        expectations: vec![
            Expectation::StaysAttached,
            Expectation::VelocityX {
                cell: None,
                min: 0.01,
                max: f64::INFINITY,
            },
        ],
        resume: None,
    }
}
