//! Mutated scene files through load, build and a few steps: whatever the
//! bytes, a clean error or a valid run, never a panic, an abort or a hang.
//!
//! The mutations start from the bundled scenes (`scenes/*.ron`): byte
//! flips, truncations, inserted and deleted characters, repeated lines, and
//! random numbers (zero, negative, huge, tiny, NaN, whole and fractional)
//! written into numeric fields. `cargo test` runs a fixed number of cases;
//! the ignored `fuzz_for_a_while` runs the same loop for
//! `CELLFLOW_FUZZ_SECONDS` (default 600) and is how docs/robustness.md's
//! fuzzing figures were made:
//!
//! ```text
//! CELLFLOW_FUZZ_SECONDS=600 cargo test --release --test scene_fuzz -- --ignored --nocapture
//! ```

use cellflow::random::SplitMix64;
use cellflow::scene::load;
use cellflow::simulation::Simulation;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Steps each valid scene takes.
const STEPS: usize = 10;

/// A case taking longer than this is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(120);

/// The bundled scenes, the corpus every mutation starts from.
fn corpus() -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenes/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).expect("readable scene"))
        })
        .collect()
}

/// The scenes of the corpus that load, build and take their steps within
/// a second as bundled: the normal test suite mutates these (a scene whose
/// layout takes seconds to generate would take its time in every case);
/// the long run takes them all.
fn quick_corpus() -> Vec<(String, Vec<u8>)> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.ron");
    corpus()
        .into_iter()
        .filter(|(_, text)| {
            let begun = Instant::now();
            run_case(&path, text);
            begun.elapsed() < Duration::from_secs(1)
        })
        .collect()
}

fn below(rng: &mut SplitMix64, n: usize) -> usize {
    ((rng.uniform() * n as f64) as usize).min(n.saturating_sub(1))
}

/// Byte ranges of the numbers written in `text`.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            || (text[i] == b'-' && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < text.len() && (text[i].is_ascii_digit() || b".eE+-".contains(&text[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// A value to write over a number.
fn strange_number(rng: &mut SplitMix64) -> String {
    const SPECIAL: [&str; 14] = [
        "0",
        "-1",
        "1e300",
        "-1e300",
        "1e-300",
        "NaN",
        "inf",
        "-inf",
        "4294967295",
        "18446744073709551615",
        "1000000",
        "0.0",
        "3",
        "-0.0",
    ];
    match below(rng, 3) {
        0 => SPECIAL[below(rng, SPECIAL.len())].to_string(),
        1 => below(rng, 40).to_string(),
        _ => {
            let exponent = -12.0 + 24.0 * rng.uniform();
            let sign = if rng.uniform() < 0.3 { -1.0 } else { 1.0 };
            format!("{:e}", sign * 10f64.powf(exponent))
        }
    }
}

/// One random mutation of `text`.
fn mutate(rng: &mut SplitMix64, text: &[u8]) -> Vec<u8> {
    let mut out = text.to_vec();
    if out.is_empty() {
        return out;
    }
    match below(rng, 7) {
        0 => {
            let i = below(rng, out.len());
            out[i] = (rng.uniform() * 256.0) as u8;
        }
        1 => out.truncate(below(rng, out.len())),
        2 => {
            let i = below(rng, out.len());
            let c = b"(),:[]\"0123456789.-eE ab_Some"[below(rng, 29)];
            out.insert(i, c);
        }
        3 => {
            let i = below(rng, out.len());
            out.remove(i);
        }
        4 => {
            let lines: Vec<&[u8]> = text.split(|&b| b == b'\n').collect();
            let k = below(rng, lines.len());
            let mut joined = Vec::new();
            for (j, line) in lines.iter().enumerate() {
                joined.extend_from_slice(line);
                joined.push(b'\n');
                if j == k {
                    joined.extend_from_slice(line);
                    joined.push(b'\n');
                }
            }
            out = joined;
        }
        _ => {
            // Numbers, once or a few times.
            for _ in 0..1 + below(rng, 3) {
                let spans = numbers(&out);
                if spans.is_empty() {
                    break;
                }
                let (a, b) = spans[below(rng, spans.len())];
                let value = strange_number(rng);
                out.splice(a..b, value.into_bytes());
            }
        }
    }
    out
}

/// What one case came to.
#[derive(Debug, PartialEq, Eq)]
enum Outcome {
    /// The file was refused with an error.
    Refused,
    /// The scene loaded but did not build.
    NotBuilt,
    /// It ran its steps (or stopped with a step error).
    Ran,
}

/// Loads, builds and steps `bytes` as a scene file at `path`.
fn run_case(path: &Path, bytes: &[u8]) -> Outcome {
    std::fs::write(path, bytes).expect("temporary file");
    let Ok(scene) = load(path) else {
        return Outcome::Refused;
    };
    let Ok(mut sim) = Simulation::from_scene(&scene) else {
        return Outcome::NotBuilt;
    };
    for _ in 0..STEPS {
        if sim.step().is_err() {
            break;
        }
    }
    Outcome::Ran
}

/// Counts of a fuzzing run.
#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    refused: usize,
    not_built: usize,
    ran: usize,
    slowest: Duration,
}

/// Runs cases mutated from `corpus` with `seed` until `enough` says stop;
/// panics (with the case written to a file) on a panic or a hang.
fn fuzz(corpus: &[(String, Vec<u8>)], seed: u64, mut enough: impl FnMut(&Tally) -> bool) -> Tally {
    assert!(corpus.len() >= 10, "the corpus is the bundled scenes");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.ron");
    let mut rng = SplitMix64(seed);
    let mut tally = Tally::default();
    // A watchdog: a case that runs past the limit ends the test with its
    // file kept for a look.
    let started_case = Arc::new(AtomicU64::new(u64::MAX));
    let epoch = Instant::now();
    let current: Arc<Mutex<Vec<u8>>> = Arc::default();
    let watchdog = {
        let started_case = Arc::clone(&started_case);
        let current = Arc::clone(&current);
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let at = started_case.load(Ordering::Relaxed);
                if at == u64::MAX - 1 {
                    return;
                }
                if at != u64::MAX
                    && epoch.elapsed().as_millis() as u64 - at > CASE_LIMIT.as_millis() as u64
                {
                    let keep = std::env::temp_dir().join("cellflow-fuzz-hang.ron");
                    std::fs::write(&keep, &*current.lock().unwrap()).ok();
                    eprintln!("a case ran past {CASE_LIMIT:?}: kept in {}", keep.display());
                    std::process::abort();
                }
            }
        })
    };
    while !enough(&tally) {
        let (name, text) = &corpus[below(&mut rng, corpus.len())];
        let mut bytes = text.clone();
        for _ in 0..1 + below(&mut rng, 3) {
            bytes = mutate(&mut rng, &bytes);
        }
        current.lock().unwrap().clone_from(&bytes);
        let begun = Instant::now();
        started_case.store(epoch.elapsed().as_millis() as u64, Ordering::Relaxed);
        let outcome = catch_unwind(AssertUnwindSafe(|| run_case(&path, &bytes)));
        started_case.store(u64::MAX, Ordering::Relaxed);
        let outcome = match outcome {
            Ok(o) => o,
            Err(_) => {
                let keep = std::env::temp_dir().join(format!("cellflow-fuzz-panic-{seed}.ron"));
                std::fs::write(&keep, &bytes).unwrap();
                panic!(
                    "case {} (a mutation of {name}) panicked; kept in {}",
                    tally.cases,
                    keep.display()
                );
            }
        };
        tally.slowest = tally.slowest.max(begun.elapsed());
        tally.cases += 1;
        match outcome {
            Outcome::Refused => tally.refused += 1,
            Outcome::NotBuilt => tally.not_built += 1,
            Outcome::Ran => tally.ran += 1,
        }
    }
    started_case.store(u64::MAX - 1, Ordering::Relaxed);
    watchdog.join().unwrap();
    tally
}

#[test]
fn mutated_scene_files_get_an_error_or_a_valid_run() {
    let tally = fuzz(&quick_corpus(), 0x5CE4E, |t| t.cases >= 400);
    println!("{tally:?}");
    // The mutations reach every stage: some files are refused, some build
    // and run.
    assert!(tally.refused > 40, "{tally:?}");
    assert!(tally.ran > 40, "{tally:?}");
}

#[test]
fn every_number_of_the_generated_scenes_takes_strange_values() {
    // Each number of each scene whose cells are generated (not listed node
    // by node), replaced in turn by a random strange value.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.ron");
    let mut rng = SplitMix64(0xF1E1D);
    let mut cases = 0;
    for (name, text) in quick_corpus() {
        let spans = numbers(&text);
        if spans.len() > 120 {
            continue;
        }
        for &(a, b) in &spans {
            let value = strange_number(&mut rng);
            let mut bytes = text.clone();
            bytes.splice(a..b, value.bytes());
            let outcome = catch_unwind(AssertUnwindSafe(|| run_case(&path, &bytes)));
            assert!(
                outcome.is_ok(),
                "{name}: {value} in place of {} (byte {a}) panicked",
                String::from_utf8_lossy(&text[a..b])
            );
            cases += 1;
        }
    }
    assert!(cases > 200, "{cases} fields");
}

#[test]
#[ignore = "long: run with --ignored (CELLFLOW_FUZZ_SECONDS, default 600)"]
fn fuzz_for_a_while() {
    let seconds: u64 = std::env::var("CELLFLOW_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let seed: u64 = std::env::var("CELLFLOW_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let start = Instant::now();
    let corpus = corpus();
    let tally = fuzz(&corpus, seed, |_| {
        start.elapsed() > Duration::from_secs(seconds)
    });
    println!(
        "fuzzed {} s from seed {seed} over {} scene files: {tally:?}",
        start.elapsed().as_secs(),
        corpus.len()
    );
}
