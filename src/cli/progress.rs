//! Progress of a settling run: an indicatif bar on a terminal, and a plain line every minute
//! (for logs).

use indicatif::{ProgressBar, ProgressStyle};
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
