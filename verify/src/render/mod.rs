//! What the `verify` binary prints: text reports (the computing crates return typed
//! values and JSON; they print nothing) and the sweep's progress bar.

mod certificate;
mod check;
mod progress;

pub use certificate::certificate;
pub use check::check_report;
pub use progress::ProgressBar;
