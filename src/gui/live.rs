//! The document's simulation, shared between the UI thread and a stepping
//! thread of its own, so that a step never holds up a frame.
//!
//! While the editor plays, the stepper advances the simulation at the chosen
//! speed (simulated time per wall second) and publishes a [`Picture`] of it,
//! at most one per frame time. Everything the UI draws each frame (the
//! canvas, the run controls, the inspector's live numbers, the plots' event
//! marks) reads the latest picture and never waits on a step. What changes or
//! needs the simulation itself (an edit, undo, a save, the Step button) locks
//! it: the stepper hands the lock over fairly after every step, so that waits
//! at most for the step in progress, and the edit lands between two steps as
//! before. Paused, the picture is made again only after the simulation was
//! locked, so a still scene costs nothing to show.

use super::picture::Picture;
use crate::observe::recorder::Recorder;
use crate::simulation::Simulation;
use crate::solver::failure::StepError;
use parking_lot::{Condvar, Mutex, MutexGuard};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Least wall time between two pictures the stepper publishes: 60 per second.
const PUBLISH_INTERVAL: Duration = Duration::from_micros(16_667);

/// Longest sleep of the stepper while it is ahead of the wall clock: short
/// enough for smooth pacing at thousands of steps per second, long enough not
/// to spin.
const PACE_TICK: Duration = Duration::from_millis(2);

/// Wall time the stepper may fall behind its speed before it stops trying to
/// catch up: a scene that steps slower than asked runs as fast as it can,
/// without racing ahead once it could.
const MAX_LAG: Duration = Duration::from_millis(100);

/// What the UI asks of the stepper.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Command {
    /// Step at this speed (simulated time per wall second); `None`: pause.
    speed: Option<f64>,
    /// End the stepper (the document closes).
    quit: bool,
}

/// The picture shown and whether the simulation may have changed since it
/// was made.
struct Shown {
    picture: Arc<Picture>,
    stale: bool,
}

/// Steps taken in the background and the wall time they took, since the UI
/// last asked.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SteppingRate {
    /// Steps taken.
    pub steps: usize,
    /// Wall time spent in them.
    pub busy: Duration,
}

/// What the UI thread and the stepper share.
struct Shared {
    sim: Mutex<Simulation>,
    shown: Mutex<Shown>,
    /// The recorder's samples the stepper moved out, for the plots.
    samples: Mutex<Recorder>,
    command: Mutex<Command>,
    /// Wakes the stepper when `command` changes.
    wake: Condvar,
    /// The step error that paused the stepper, until the UI takes it.
    failure: Mutex<Option<StepError>>,
    rate: Mutex<SteppingRate>,
    /// Asked for a new frame after each published picture.
    repaint: Mutex<Option<egui::Context>>,
}

impl Shared {
    /// Moves the simulation's new recorder samples to where the UI takes them.
    fn keep_samples(&self, sim: &mut Simulation) {
        let mut recorder = sim.recorder_mut();
        let mut kept = self.samples.lock();
        kept.cells.append(&mut recorder.cells);
        kept.clusters.append(&mut recorder.clusters);
        kept.system.append(&mut recorder.system);
    }

    /// Makes the picture of `sim` the one shown and asks for a frame.
    fn publish(&self, sim: &Simulation) {
        let earlier = self.shown.lock().picture.clone();
        let picture = Arc::new(Picture::of(sim, Some(&earlier)));
        *self.shown.lock() = Shown {
            picture,
            stale: false,
        };
        if let Some(ctx) = self.repaint.lock().as_ref() {
            ctx.request_repaint();
        }
    }
}

/// The simulation of an open document and its stepper.
pub struct Live {
    shared: Arc<Shared>,
    /// The stepping thread, started when the document first plays.
    stepper: Option<JoinHandle<()>>,
}

impl Live {
    /// Shares `sim`; nothing steps until [`Live::run`].
    pub fn new(sim: Simulation) -> Self {
        let picture = Arc::new(Picture::of(&sim, None));
        let shared = Shared {
            sim: Mutex::new(sim),
            shown: Mutex::new(Shown {
                picture,
                stale: false,
            }),
            samples: Mutex::new(Recorder::default()),
            command: Mutex::new(Command::default()),
            wake: Condvar::new(),
            failure: Mutex::new(None),
            rate: Mutex::new(SteppingRate::default()),
            repaint: Mutex::new(None),
        };
        Self {
            shared: Arc::new(shared),
            stepper: None,
        }
    }

    /// The simulation itself, waiting for the step in progress if it is
    /// running. The picture is made again after it (paused) or with the next
    /// step (running), since the caller may change the state.
    pub fn lock(&self) -> MutexGuard<'_, Simulation> {
        let sim = self.shared.sim.lock();
        self.shared.shown.lock().stale = true;
        sim
    }

    /// Puts `sim` in place of the simulation (a rebuild: Reset, undo to
    /// other geometry); the old one's samples not yet taken go with it.
    pub fn replace(&self, sim: Simulation) {
        let mut current = self.lock();
        *current = sim;
        *self.shared.samples.lock() = Recorder::default();
    }

    /// Whether the stepper is asked to step.
    pub fn running(&self) -> bool {
        self.shared.command.lock().speed.is_some()
    }

    /// The latest picture of the simulation. Running, the one the stepper
    /// published last (never waiting on a step); paused, one of the current
    /// state, made again only if the simulation was locked since.
    pub fn picture(&self) -> Arc<Picture> {
        let stale = self.shared.shown.lock().stale;
        if stale && !self.running() {
            let sim = self.shared.sim.lock();
            self.shared.publish(&sim);
        }
        self.shared.shown.lock().picture.clone()
    }

    /// Steps once on the calling thread (the Step button), keeping the
    /// recorder's samples for [`Live::take_samples`].
    pub fn step(&self) -> Result<(), StepError> {
        let mut sim = self.lock();
        let stepped = sim.step();
        self.shared.keep_samples(&mut sim);
        stepped
    }

    /// Steps in the background at `speed` (simulated time per wall second),
    /// or pauses the stepper (`None`); `repaint` is asked for a frame after
    /// each picture. The stepper starts with the first run.
    /// Fails only if the stepping thread cannot be started.
    pub fn run(&mut self, speed: Option<f64>, repaint: &egui::Context) -> std::io::Result<()> {
        if speed.is_some() && self.stepper.is_none() {
            *self.shared.repaint.lock() = Some(repaint.clone());
            let shared = self.shared.clone();
            let handle = std::thread::Builder::new()
                .name("cellflow stepper".into())
                .spawn(move || step_in_background(&shared))?;
            self.stepper = Some(handle);
        }
        let mut command = self.shared.command.lock();
        if command.speed != speed {
            command.speed = speed;
            self.shared.wake.notify_all();
        }
        Ok(())
    }

    /// The recorder's samples since the last call.
    pub fn take_samples(&self) -> Recorder {
        std::mem::take(&mut *self.shared.samples.lock())
    }

    /// The step error that paused the stepper, if one did since the last call.
    pub fn take_failure(&self) -> Option<StepError> {
        self.shared.failure.lock().take()
    }

    /// Steps taken in the background and their wall time since the last call.
    pub fn take_rate(&self) -> SteppingRate {
        std::mem::take(&mut *self.shared.rate.lock())
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.shared.command.lock().quit = true;
        self.shared.wake.notify_all();
        if let Some(stepper) = self.stepper.take() {
            let _ = stepper.join();
        }
    }
}

/// Where the run's pacing starts: the wall instant and the simulated time
/// then. Simulated time is due at `speed` per wall second from there.
#[derive(Clone, Copy)]
struct Pace {
    wall: Instant,
    t: f64,
    speed: f64,
}

impl Pace {
    fn due(&self, now: Instant) -> f64 {
        self.t + self.speed * now.duration_since(self.wall).as_secs_f64()
    }
}

/// The stepper's loop: waits while paused; running, steps while simulated
/// time is due at the set speed, publishes a picture at most every
/// [`PUBLISH_INTERVAL`], and sleeps at most [`PACE_TICK`] while ahead. A
/// step error pauses it and is kept for the UI.
fn step_in_background(shared: &Shared) {
    let mut pace: Option<Pace> = None;
    // The simulated time when the stepper last let the simulation go: another
    // time means the UI changed the state (Reset, undo, Step), and the pace
    // starts anew.
    let mut last_t = f64::NAN;
    let mut published = Instant::now();
    loop {
        {
            let mut command = shared.command.lock();
            while command.speed.is_none() && !command.quit {
                pace = None;
                shared.wake.wait(&mut command);
            }
            if command.quit {
                return;
            }
        }
        let mut sim = shared.sim.lock();
        // Asked again with the simulation held: once a pause is asked and the
        // UI has locked the simulation after it, no further step is taken.
        let Some(speed) = shared.command.lock().speed else {
            continue;
        };
        let now = Instant::now();
        let mut p = match pace {
            Some(p) if p.speed == speed && sim.time() == last_t => p,
            _ => Pace {
                wall: now,
                t: sim.time(),
                speed,
            },
        };
        let behind = p.due(now) - sim.time();
        let ahead = behind <= 0.5 * sim.dt();
        if !ahead {
            let start = Instant::now();
            let stepped = sim.step();
            let busy = start.elapsed();
            shared.keep_samples(&mut sim);
            shared.shown.lock().stale = true;
            {
                let mut rate = shared.rate.lock();
                rate.steps += 1;
                rate.busy += busy;
            }
            if let Err(e) = stepped {
                shared.publish(&sim);
                *shared.failure.lock() = Some(e);
                shared.command.lock().speed = None;
                continue;
            }
            if behind > speed * MAX_LAG.as_secs_f64() {
                // Too far behind: run as fast as the steps go, from here.
                p = Pace {
                    wall: Instant::now(),
                    t: sim.time(),
                    speed,
                };
            }
        }
        pace = Some(p);
        last_t = sim.time();
        if shared.shown.lock().stale && published.elapsed() >= PUBLISH_INTERVAL {
            shared.publish(&sim);
            published = Instant::now();
        }
        MutexGuard::unlock_fair(sim);
        if ahead {
            let mut command = shared.command.lock();
            if command.speed == Some(speed) && !command.quit {
                shared.wake.wait_for(&mut command, PACE_TICK);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Live, Simulation};
    use crate::scene::default_scene;
    use std::time::{Duration, Instant};

    /// The default scene (the 4-cell cluster, explicit dt 1e-4), with `dt`
    /// and without remeshing if `dt` is given (a diverging mesh then fails
    /// the step's checks, whatever the remeshing's own checks would say).
    fn live(dt: Option<f64>) -> Live {
        let mut scene = default_scene();
        if let Some(dt) = dt {
            scene.integrator.dt = dt;
            scene.remesh = None;
        }
        Live::new(Simulation::from_scene(&scene).unwrap())
    }

    /// Waits (in wall time: the stepper runs on its own thread) until `done`.
    fn wait_for(what: &str, done: impl Fn() -> bool) {
        let start = Instant::now();
        while !done() {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no {what} after 60 s"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn steps_in_the_background_never_ahead_of_its_speed() {
        let mut live = live(None);
        let ctx = egui::Context::default();
        let start = Instant::now();
        live.run(Some(0.5), &ctx).unwrap();
        wait_for("pictures of 100 steps", || live.picture().steps >= 100);
        let sim = live.lock();
        let paced = 0.5 * start.elapsed().as_secs_f64();
        assert!(
            sim.time() <= paced + sim.dt(),
            "t = {} ahead of speed x wall time {paced}",
            sim.time()
        );
        drop(sim);
        let rate = live.take_rate();
        assert!(rate.steps >= 100 && rate.busy > Duration::ZERO);
        let samples = std::cell::Cell::new(0);
        wait_for("recorder samples for the plots", || {
            samples.set(samples.get() + live.take_samples().cells.len());
            samples.get() > 0
        });
    }

    #[test]
    fn no_step_follows_a_pause_once_the_simulation_is_locked() {
        let mut live = live(None);
        let ctx = egui::Context::default();
        live.run(Some(10.0), &ctx).unwrap();
        wait_for("50 steps", || live.picture().steps >= 50);
        live.run(None, &ctx).unwrap();
        let steps = live.lock().steps();
        std::thread::sleep(Duration::from_millis(50));
        assert_eq!(live.lock().steps(), steps);
        assert_eq!(
            live.picture().steps,
            steps,
            "paused, the picture is current"
        );
    }

    #[test]
    fn an_edit_while_running_lands_between_steps_and_the_run_goes_on() {
        let mut live = live(None);
        let ctx = egui::Context::default();
        live.run(Some(1.0), &ctx).unwrap();
        wait_for("a step", || live.picture().steps > 0);
        let steps = {
            let mut sim = live.lock();
            sim.set_polarity(0, 1.0).unwrap();
            sim.steps()
        };
        wait_for("steps after the edit", || live.picture().steps > steps + 10);
        let pic = live.picture();
        let cell = pic.cells.iter().find(|c| c.id == 0).unwrap();
        assert_eq!(cell.polarity, 1.0);
    }

    #[test]
    fn a_step_error_pauses_the_stepper_and_waits_for_the_ui() {
        // Far beyond the explicit stability limit: the mesh diverges within
        // a few steps.
        let mut live = live(Some(0.0187));
        let ctx = egui::Context::default();
        live.run(Some(100.0), &ctx).unwrap();
        wait_for("the stepper to pause", || !live.running());
        let error = live.take_failure().expect("the error is kept");
        assert!(error.to_string().contains("dt"), "the remedy: {error}");
        assert!(live.take_failure().is_none(), "taken once");
        let steps = live.lock().steps();
        assert_eq!(
            live.picture().steps,
            steps,
            "the picture shows where it stopped"
        );
    }

    #[test]
    fn a_replaced_simulation_drops_the_old_ones_samples() {
        let live = live(None);
        for _ in 0..200 {
            live.step().unwrap();
        }
        live.replace(Simulation::from_scene(&default_scene()).unwrap());
        let samples = live.take_samples();
        assert!(samples.cells.is_empty() && samples.clusters.is_empty());
        assert_eq!(live.picture().steps, 0);
    }
}
