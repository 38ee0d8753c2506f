//! Robust wall-clock timing of the sphere benchmark system, for comparing code changes on
//! a noisy host (criterion's `cargo bench --bench dem_step -- spheres` is the recorded figure):
//!
//! ```sh
//! cargo run --release --example time_sphere_step -- REPS STEPS [BED]
//! ```
//!
//! Builds [`quicksand::dem::testing::sphere_box`] (about 30 s), then on 1 and on 2 threads
//! times `REPS` (default 30) runs of `STEPS` (default 200) steps each and prints the best and
//! the median particle-steps per second (the best is the least disturbed by other load), then
//! times `REPS x STEPS` single steps and prints the median step (which leaves out the host's
//! pauses and the broad-phase rebuilds).
//!
//! With `BED` (a file name), the settled bed is read from it if it exists, else written to it
//! (grain state and contact history, JSON): then `valgrind --tool=callgrind` can count the
//! instructions of a few steps (`REPS` 1, `STEPS` 0 and 10) without 83,000 settling steps.

use quicksand::dem::SavedContacts;
use quicksand::dem::testing::{sphere_box, sphere_box_resume, sphere_box_start};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args.get(1).map_or(Ok(30), |s| s.parse())?;
    let steps: u64 = args.get(2).map_or(Ok(200), |s| s.parse())?;
    let bed = match args.get(3) {
        Some(file) if std::path::Path::new(file).exists() => {
            let (state, contacts): (_, SavedContacts) =
                serde_json::from_str(&std::fs::read_to_string(file)?)?;
            let mut bed = sphere_box_resume(&sphere_box_start()?, state)?;
            bed.restore_contacts(&contacts)?;
            bed
        }
        Some(file) => {
            let bed = sphere_box(0.05)?;
            let saved = (bed.state(), bed.saved_contacts());
            std::fs::write(file, serde_json::to_string(&saved)?)?;
            bed
        }
        None => sphere_box(0.05)?,
    };
    let n = bed.state().len() as f64;
    // A loaded bed has no contacts evaluated yet: one step on a copy counts them.
    let mut probe = bed.clone();
    probe.step();
    println!(
        "{} spheres, coordination {:.2}",
        bed.state().len(),
        probe.coordination_number()
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let mut sys = bed.clone();
        let mut rates: Vec<f64> = pool.install(|| {
            sys.steps(steps);
            (0..reps)
                .map(|_| {
                    let t = std::time::Instant::now();
                    sys.steps(steps);
                    n * steps as f64 / t.elapsed().as_secs_f64()
                })
                .collect()
        });
        rates.sort_by(f64::total_cmp);
        // Single steps, timed one by one: the median step leaves out the host's pauses
        // and the broad-phase rebuilds, which the runs' rates include.
        let mut times: Vec<f64> = pool.install(|| {
            (0..steps * reps as u64)
                .map(|_| {
                    let t = std::time::Instant::now();
                    sys.step();
                    t.elapsed().as_secs_f64()
                })
                .collect()
        });
        times.sort_by(f64::total_cmp);
        let median_step = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "{threads} thread(s): best {:.3e}, median {:.3e} particle-steps/s; median single \
             step {:.1} us ({:.3e} particle-steps/s)",
            rates.last().copied().unwrap_or(f64::NAN),
            rates.get(reps / 2).copied().unwrap_or(f64::NAN),
            median_step * 1e6,
            n / median_step
        );
    }
    Ok(())
}
