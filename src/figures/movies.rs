//! Movies of the paper's setups, rendered offscreen and encoded as GIF (and
//! as MP4 through ffmpeg when it is installed).

use super::context::{Context, Finding};
use super::drive::{drive, packed_now};
use super::error::FigureError;
use super::gif::{Frame, write_gif};
use crate::physics::packed::Packed;
use crate::physics::params::Walls;
use crate::render::{RenderOptions, View, fit_view, render};
use crate::scene::{Scene, load};
use std::path::Path;

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;

/// Collects frames at a fixed simulated-time interval, the view's size fixed
/// by the first frame and its centre following the cells.
pub struct MovieWriter {
    every: f64,
    next: f64,
    half_width: Option<f64>,
    walls: Option<Walls>,
    frames: Vec<Frame>,
}

impl MovieWriter {
    /// A movie of `scene` with one frame every `every` time units.
    pub fn new(scene: &Scene, every: f64) -> Self {
        Self {
            every,
            next: scene.run.start_time,
            half_width: None,
            walls: scene.walls,
            frames: vec![],
        }
    }

    /// Renders a frame if one is due at time `t`.
    pub fn offer(&mut self, t: f64, packed: &Packed) {
        if t + 1e-9 < self.next {
            return;
        }
        self.next += self.every;
        let aspect = WIDTH as f64 / HEIGHT as f64;
        let (centre, fitted) = fit_view(&packed.pos, self.walls.as_ref(), 1.0, aspect);
        let half_width = *self.half_width.get_or_insert(fitted);
        let opts = RenderOptions {
            width: WIDTH,
            height: HEIGHT,
            view: View::Fixed { centre, half_width },
            ..RenderOptions::default()
        };
        let pix = render(packed, self.walls.as_ref(), &opts);
        self.frames.push(Frame {
            width: WIDTH as u16,
            height: HEIGHT as u16,
            rgba: pix.data().to_vec(),
        });
    }

    /// Number of frames so far.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether no frame was taken.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Writes the GIF (10 frames per second) and, with ffmpeg on the PATH, an MP4 next to it.
    pub fn save(&self, path: &Path) -> Result<(), FigureError> {
        let write_error = |source| FigureError::Write {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(write_error)?;
        let mut w = std::io::BufWriter::new(file);
        write_gif(&mut w, &self.frames, 10).map_err(write_error)?;
        drop(w);
        if ffmpeg_available() {
            let mp4 = path.with_extension("mp4");
            let _ = std::process::Command::new("ffmpeg")
                .args(["-y", "-loglevel", "error", "-i"])
                .arg(path)
                .args([
                    "-movflags",
                    "faststart",
                    "-pix_fmt",
                    "yuv420p",
                    "-vf",
                    "scale=trunc(iw/2)*2:trunc(ih/2)*2",
                ])
                .arg(&mp4)
                .status();
        }
        Ok(())
    }
}

fn ffmpeg_available() -> bool {
    std::process::Command::new("ffmpeg")
        .arg("-version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The movie setups: (file stem, scene, t_end in quick mode, t_end in full mode, frame interval).
const MOVIES: [(&str, &str, f64, f64, f64); 6] = [
    ("S1_round_cell", "fig2a_round_cell.ron", 10.0, 20.0, 0.25),
    ("3A_walls", "fig3a_walls.ron", 6.0, 12.0, 0.1),
    ("S3_cluster_n4", "fig4_cluster_n4.ron", 10.0, 20.0, 0.25),
    ("S9_cluster_n10", "fig4_cluster_n10.ron", 10.0, 20.0, 0.25),
    (
        "S11_rotation_gb02",
        "fig5_rotation_gb02.ron",
        12.0,
        30.0,
        0.25,
    ),
    ("S13_alignment", "velocity_alignment.ron", 20.0, 50.0, 0.5),
];

/// Renders every movie setup (the Fig. 2D movie comes with that figure).
pub fn movies(ctx: &Context) -> Result<Finding, FigureError> {
    let out = ctx.dir("movies")?;
    let quick = ctx.mode == super::Mode::Quick;
    let results: Vec<Result<String, FigureError>> = {
        use rayon::prelude::*;
        MOVIES
            .par_iter()
            .map(|&(stem, file, tq, tf, every)| {
                let mut scene = load(&ctx.scene_path(file))?;
                scene.run.t_end = if quick { tq } else { tf };
                scene.run.sample_interval = scene.run.sample_interval.min(every);
                let mut movie = MovieWriter::new(&scene, every);
                drive(&scene, |sim| movie.offer(sim.time(), &packed_now(sim)))?;
                movie.save(&out.join(format!("{stem}.gif")))?;
                Ok(format!(
                    "- `movies/{stem}.gif`: {file}, t = 0..{}, {} frames",
                    scene.run.t_end,
                    movie.len()
                ))
            })
            .collect()
    };
    let mut lines = vec![];
    for r in results {
        lines.push(r?);
    }
    if ffmpeg_available() {
        lines.push("- ffmpeg found: MP4 copies written next to the GIFs".into());
    } else {
        lines.push("- ffmpeg not installed: GIF only".into());
    }
    Ok(Finding {
        figure: "Movies".into(),
        claim: "Movies S1-S14 show the paper's setups in motion.".into(),
        lines,
        files: vec!["movies/*.gif".into(), "fig2d/fig2d_movie.gif".into()],
    })
}
