//! Progress of a settling run: an indicatif bar on a terminal, and a plain line every minute
//! (for logs).

use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use quicksand::scenario::deposit::SettleProgress;
use std::time::{Duration, Instant};

pub struct Settling {
    bar: ProgressBar,
    start: Instant,
    last_line: Instant,
    target: f64,
}

impl Settling {
    pub fn new(max_steps: u64, target: f64) -> Settling {
        let bar = ProgressBar::new(max_steps);
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} steps {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        let now = Instant::now();
        Settling {
            bar,
            start: now,
            last_line: now,
            target,
        }
    }

    pub fn update(&mut self, p: &SettleProgress) {
        let msg = format!(
            "KE/PE {:.2e} (target {:.0e}), base load {:.4}, {} contacts",
            p.ke_ratio, self.target, p.base_load_ratio, p.contacts
        );
        self.bar.set_position(p.steps);
        self.bar.set_message(msg.clone());
        if self.bar.is_hidden() && self.last_line.elapsed() >= Duration::from_secs(60) {
            self.last_line = Instant::now();
            println!(
                "[{:7.0} s] step {} (t = {:.5} s): {msg}",
                self.start.elapsed().as_secs_f64(),
                p.steps,
                p.time
            );
        }
    }

    pub fn finish(&self) {
        self.bar.finish();
        println!(
            "settled in {:.1} s wall time",
            self.start.elapsed().as_secs_f64()
        );
    }
}

/// The user's side of `quicksand run` (`experiment::Watch`): on a terminal, a bar per coupled
/// phase with its model and prototype time, steps per second and ETA, the run's lines printed
/// above it; elsewhere (CI, logs, nohup) the bar is hidden and the lines, timestamped, are all.
pub struct Run {
    start: Instant,
    bar: Option<(&'static str, ProgressBar)>,
}

impl Run {
    pub fn new() -> Run {
        Run {
            start: Instant::now(),
            bar: None,
        }
    }

    fn finish_bar(&mut self) {
        if let Some((_, bar)) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        self.finish_bar();
    }
}

impl quicksand::experiment::Watch for Run {
    fn line(&mut self, text: &str) {
        let line = format!("[{:>6.0} s] {text}", self.start.elapsed().as_secs_f64());
        match &self.bar {
            Some((_, bar)) if !bar.is_hidden() => bar.println(line),
            _ => println!("{line}"),
        }
    }

    fn progress(&mut self, p: &quicksand::experiment::Progress<'_>) {
        if self.bar.as_ref().is_none_or(|(phase, _)| *phase != p.phase) {
            self.finish_bar();
            let bar = ProgressBar::new(p.total);
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix:>9} [{bar:30}] {pos}/{len} steps, {rate}, ETA {eta} {msg}",
                )
                .expect("valid template")
                .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.0} steps/s", s.per_sec());
                })
                .progress_chars("=> "),
            );
            bar.set_prefix(p.phase);
            self.bar = Some((p.phase, bar));
        }
        if let Some((_, bar)) = &self.bar {
            bar.set_position(p.steps);
            let ru =
                p.ru.iter()
                    .map(|v| format!("{v:.2}"))
                    .collect::<Vec<_>>()
                    .join(" ");
            let msg = if p.until.is_nan() {
                // The deposit's settling phases: DEM steps, no run clock to show.
                "DEM steps".to_string()
            } else {
                format!(
                    "t {:.4} s model ({:.3} s prototype), r_u {ru}",
                    p.time,
                    p.time * p.scale
                )
            };
            bar.set_message(msg);
        }
    }
}
