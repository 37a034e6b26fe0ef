//! A sweep's progress on stderr: a bar with rate and ETA (indicatif) on a terminal, a plain line
//! every tenth of the runs when not.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

/// Progress over `total` runs, shared by the pool's threads.
pub struct Progress {
    total: usize,
    done: AtomicUsize,
    start: Instant,
    bar: Option<ProgressBar>,
    /// Plain mode: the next count at which a line is printed.
    next_line: Mutex<usize>,
    on: bool,
}

impl Progress {
    /// Progress of `total` runs (silent unless `on`).
    pub fn new(total: usize, on: bool) -> Self {
        let bar = (on && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}  {elapsed_precise}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        });
        Self {
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
            bar,
            next_line: Mutex::new(step(total)),
            on,
        }
    }

    /// One run finished.
    pub fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        if !self.on {
            return;
        }
        let mut next = self.next_line.lock().unwrap_or_else(|e| e.into_inner());
        if done >= *next && done < self.total {
            *next = done + step(self.total);
            let s = self.start.elapsed().as_secs_f64();
            let rate = done as f64 / s.max(1e-9);
            let eta = (self.total - done) as f64 / rate;
            eprintln!(
                "sweep: {done}/{} runs ({:.0} %), {rate:.1} runs/s, ETA {eta:.0} s",
                self.total,
                100.0 * done as f64 / self.total as f64
            );
        }
    }

    /// All runs finished.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Runs between two plain lines: a tenth of the sweep (at least one).
fn step(total: usize) -> usize {
    (total / 10).max(1)
}
