//! Fuzzing the scenario reader: every mutation of a valid scenario file (a value replaced by
//! a hostile one, a line deleted or duplicated, bytes inserted) is either read into a plan
//! that holds finite steps, or refused with a message; it never panics. The suite runs a few hundred cases; the long run is
//! `QUICKSAND_FUZZ_SECONDS=600 cargo test --release --test scenario_fuzz -- --ignored`.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use quicksand::io::scenario;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Mutated files that were accepted (the rest were refused).
static ACCEPTED: AtomicU64 = AtomicU64::new(0);

const HOSTILE: &[&str] = &[
    "-1",
    "0",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "\"x\"",
    "\"\"",
    "[]",
    "[1, 2]",
    "[-1.0]",
    "[nan]",
    "{}",
    "true",
    "18446744073709551616",
    "-9223372036854775808",
    "4294967296",
    "1e-30",
    "3",
    "0.5",
    "100000",
    "\"depth\"",
    "\"volume\"",
];

fn base() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-level.toml");
    std::fs::read_to_string(path).unwrap()
}

#[derive(Debug, Clone)]
enum Mutation {
    Value(usize, usize),
    Delete(usize),
    Duplicate(usize),
    Insert(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..HOSTILE.len()).prop_map(|(l, v)| Mutation::Value(l, v)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => (any::<usize>(), "[ -~\\n]{0,12}").prop_map(|(at, s)| Mutation::Insert(at, s)),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in muts {
        if lines.is_empty() {
            break;
        }
        match m {
            Mutation::Value(l, v) => {
                let l = l % lines.len();
                if let Some(eq) = lines[l].find('=') {
                    let key = lines[l][..eq].to_string();
                    lines[l] = format!("{key}= {}", HOSTILE[*v]);
                }
            }
            Mutation::Delete(l) => {
                let l = l % lines.len();
                lines.remove(l);
            }
            Mutation::Duplicate(l) => {
                let l = l % lines.len();
                let dup = lines[l].clone();
                lines.insert(l, dup);
            }
            Mutation::Insert(at, s) => {
                let l = at % lines.len();
                let line = &mut lines[l];
                let mut k = (at / 7) % (line.len() + 1);
                while !line.is_char_boundary(k) {
                    k -= 1;
                }
                line.insert_str(k, s);
            }
        }
    }
    lines.join("\n")
}

/// One case: read, and if accepted, the prediction the run prints first.
fn case(text: &str) -> Result<(), TestCaseError> {
    match scenario::parse(text) {
        Ok((_, plan)) => {
            ACCEPTED.fetch_add(1, Ordering::Relaxed);
            // An accepted plan has finite, positive steps and a positive end.
            let dt = plan.saturation.dt_dem;
            prop_assert!(dt.is_finite() && dt > 0.0, "dt {dt}");
            prop_assert!(
                plan.end.is_finite() && plan.end >= plan.relax_end,
                "{plan:?}"
            );
            let d = plan.drainage(0.05, 0.45);
            prop_assert!(!d.time.is_nan() || plan.saturation.sph.mu == 0.0);
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("scenario ") && msg.len() > 12, "{msg}");
        }
    }
    Ok(())
}

/// Runs batches of `cases` mutated files, each batch from its own seed, until `budget` has
/// passed (at least one batch); the number of files tried.
fn fuzz(cases: u32, budget: Duration) -> u64 {
    let text = base();
    let t0 = Instant::now();
    let mut ran = 0u64;
    let mut batch = 0u64;
    while ran == 0 || t0.elapsed() < budget {
        // A runner counts its cases once: a fresh one, on a fresh seed, per batch.
        let mut seed = [0u8; 32];
        seed[..8].copy_from_slice(&batch.to_le_bytes());
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed);
        let config = Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner = TestRunner::new_with_rng(config, rng);
        runner
            .run(&proptest::collection::vec(mutation(), 1..6), |muts| {
                case(&apply(&text, &muts))
            })
            .unwrap();
        ran += cases as u64;
        batch += 1;
    }
    ran
}

#[test]
fn mutated_scenarios_are_read_or_refused_never_a_panic() {
    let ran = fuzz(400, Duration::ZERO);
    let accepted = ACCEPTED.load(Ordering::Relaxed);
    eprintln!("fuzz: {ran} mutated scenarios, {accepted} accepted");
    // Both outcomes are exercised: some mutations leave a valid file.
    assert!(
        ran >= 400 && accepted > 0 && accepted < ran,
        "{accepted} of {ran}"
    );
}

#[test]
#[ignore = "the long fuzz run: QUICKSAND_FUZZ_SECONDS (default 600) of mutations"]
fn mutated_scenarios_for_minutes() {
    let secs = std::env::var("QUICKSAND_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let t0 = Instant::now();
    let ran = fuzz(5_000, Duration::from_secs(secs));
    eprintln!(
        "fuzz: {ran} mutated scenarios in {:.0} s ({} accepted), no panic",
        t0.elapsed().as_secs_f64(),
        ACCEPTED.load(Ordering::Relaxed)
    );
}
