//! The sweep's progress bar.

use fxt_certify::SweepObserver;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A progress bar on standard error (drawn only on a terminal, so `--json` output and
/// logs stay clean): runs done, violating runs so far, elapsed time and ETA.
pub struct ProgressBar {
    bar: indicatif::ProgressBar,
    violations: AtomicUsize,
}

impl Default for ProgressBar {
    fn default() -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(
            None,
            indicatif::ProgressDrawTarget::stderr_with_hz(4),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} runs, {msg}, {elapsed} elapsed, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self {
            bar,
            violations: AtomicUsize::new(0),
        }
    }
}

impl SweepObserver for ProgressBar {
    fn started(&self, runs: usize, model: &str) {
        self.violations.store(0, Ordering::Relaxed);
        self.bar.reset();
        self.bar.set_length(runs as u64);
        self.bar.set_prefix(format!("certify {model}"));
        self.bar.set_message("0 violating");
    }

    fn run_done(&self, violates: bool) {
        if violates {
            let k = self.violations.fetch_add(1, Ordering::Relaxed) + 1;
            self.bar.set_message(format!("{k} violating"));
        }
        self.bar.inc(1);
    }

    fn finished(&self) {
        self.bar.finish_and_clear();
    }
}
