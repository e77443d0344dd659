//! Running a corpus: each case on a thread of its own with a time limit and panics
//! caught ([`run_limited`]), outcomes counted and failures listed ([`Tally`]), and the
//! committed list of mutants that once failed ([`parse_regressions`]); a binary run with a
//! time limit ([`run_binary`]) and the check of its output for `NaN`/`inf`
//! ([`non_finite_token`]).

use crate::Mutant;
use std::collections::BTreeMap;
use std::sync::mpsc;
use std::time::Duration;

/// How one mutant ended.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// A typed error, at the named stage (for example `load (manifest)`).
    Refused(String),
    /// Every result finite.
    Finite,
    /// Failure: a panic, with its message.
    Panic(String),
    /// Failure: a non-finite value in a result, with where it was.
    NonFinite(String),
    /// Failure: the time limit passed.
    Hang,
}

impl Outcome {
    /// A panic, a non-finite value or a hang.
    pub fn failed(&self) -> bool {
        matches!(
            self,
            Outcome::Panic(_) | Outcome::NonFinite(_) | Outcome::Hang
        )
    }

    /// The line of the printed count.
    pub fn label(&self) -> String {
        match self {
            Outcome::Refused(stage) => format!("error at {stage}"),
            Outcome::Finite => "finite results".into(),
            Outcome::Panic(_) => "PANIC".into(),
            Outcome::NonFinite(_) => "NON-FINITE".into(),
            Outcome::Hang => "HANG".into(),
        }
    }
}

/// Run `case` on a thread of its own, at most `limit`; a panic is caught and reported as
/// [`Outcome::Panic`], a case still running after `limit` as [`Outcome::Hang`] (its
/// thread is left behind: the corpus fails anyway).
pub fn run_limited(limit: Duration, case: impl FnOnce() -> Outcome + Send + 'static) -> Outcome {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(case));
        let outcome = r.unwrap_or_else(|p| {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Outcome::Panic(msg)
        });
        let _ = tx.send(outcome);
    });
    rx.recv_timeout(limit).unwrap_or(Outcome::Hang)
}

/// Counts of each outcome, and the failed mutants as regression-list lines.
#[derive(Debug, Default)]
pub struct Tally {
    pub counts: BTreeMap<String, usize>,
    /// `kind base seed description  => outcome`.
    pub failures: Vec<String>,
}

impl Tally {
    /// Count mutant `m` of input `kind` made from `base`.
    pub fn add(&mut self, kind: &str, base: &str, m: &Mutant, o: &Outcome) {
        *self.counts.entry(o.label()).or_default() += 1;
        if o.failed() {
            self.failures.push(format!(
                "{kind} {base} {} {}  => {o:?}",
                m.seed, m.description
            ));
        }
    }

    /// Number of mutants counted.
    pub fn total(&self) -> usize {
        self.counts.values().sum()
    }

    /// The counts, one outcome a line, under `what: N mutants`.
    pub fn report(&self, what: &str) -> String {
        let mut s = format!("{what}: {} mutants\n", self.total());
        for (label, n) in &self.counts {
            s += &format!("  {n:>5}  {label}\n");
        }
        s
    }
}

/// One line of a committed regression list: `kind base seed description`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Regression {
    pub kind: String,
    pub base: String,
    pub seed: u64,
    /// What the mutation did ([`Mutant::description`]): a replay checks that the mutator
    /// still makes the same mutant.
    pub description: String,
}

/// The regression list `text`: one mutant a line, `#` comments and blank lines ignored.
/// An error names the line that is not `kind base seed description`.
pub fn parse_regressions(text: &str) -> Result<Vec<Regression>, String> {
    text.lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .map(|(k, l)| {
            let mut parts = l.splitn(4, ' ');
            let (kind, base, seed, description) =
                (parts.next(), parts.next(), parts.next(), parts.next());
            match (kind, base, seed.and_then(|s| s.parse().ok()), description) {
                (Some(kind), Some(base), Some(seed), Some(description)) => Ok(Regression {
                    kind: kind.into(),
                    base: base.into(),
                    seed,
                    description: description.into(),
                }),
                _ => Err(format!("line {k}: not `kind base seed description`: {l:?}")),
            }
        })
        .collect()
}

/// The first word of `text` that is a non-finite number as Rust or Python print one.
pub fn non_finite_token(text: &str) -> Option<String> {
    let bad = [
        "NaN",
        "nan",
        "inf",
        "-inf",
        "+inf",
        "Infinity",
        "-Infinity",
        "infinity",
    ];
    text.split(|c: char| c.is_whitespace() || ",;:()[]{}=\"'".contains(c))
        .find(|w| bad.contains(w))
        .map(|w| {
            let at = text.find(w).unwrap_or(0);
            let from = text[..at]
                .char_indices()
                .rev()
                .nth(40)
                .map_or(0, |(i, _)| i);
            let to = (at + w.len() + 20).min(text.len());
            let to = (to..=text.len())
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(text.len());
            format!("{w:?} in …{}…", &text[from..to])
        })
}

/// Runs `bin args`, killed after `limit`: `(exit status, stdout, stderr)`, `None`
/// for a hang. The pipes are read while it runs (a `--json` report fills a pipe).
pub fn run_binary(
    bin: &str,
    args: &[String],
    limit: std::time::Duration,
) -> Option<(Option<i32>, String, String)> {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(bin)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let reader = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut b = Vec::new();
            let _ = r.read_to_end(&mut b);
            String::from_utf8_lossy(&b).into_owned()
        })
    };
    let out = reader(Box::new(child.stdout.take().expect("stdout")));
    let err = reader(Box::new(child.stderr.take().expect("stderr")));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    let (out, err) = (
        out.join().unwrap_or_default(),
        err.join().unwrap_or_default(),
    );
    status.map(|s| (s.code(), out, err))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panics_and_hangs_are_caught() {
        // Generous for the cases that end (printing a panic's backtrace takes time).
        let limit = Duration::from_secs(30);
        assert_eq!(run_limited(limit, || Outcome::Finite), Outcome::Finite);
        let o = run_limited(limit, || panic!("boom"));
        assert_eq!(o, Outcome::Panic("boom".into()));
        let o = run_limited(Duration::from_millis(100), || {
            std::thread::sleep(Duration::from_secs(3));
            Outcome::Finite
        });
        assert_eq!(o, Outcome::Hang);
    }

    #[test]
    fn non_finite_words_are_found_and_prose_is_not() {
        assert!(non_finite_token("H = [1.0, NaN]").is_some());
        assert!(non_finite_token("x: -inf,").is_some());
        assert!(non_finite_token("infinite at e = 0; inf*0; [1,2)").is_none());
    }

    #[test]
    fn regression_lines_parse() {
        let r =
            parse_regressions("# c\n\nurdf paper 12 number 0.5 at byte 3 -> \"nan\"\n").unwrap();
        assert_eq!(r[0].seed, 12);
        assert_eq!(r[0].description, "number 0.5 at byte 3 -> \"nan\"");
        assert!(parse_regressions("urdf paper x y").is_err());
    }

    #[test]
    fn tally_counts_and_lists_failures() {
        let m = Mutant {
            seed: 3,
            description: "d".into(),
            text: String::new(),
        };
        let mut t = Tally::default();
        t.add("urdf", "b", &m, &Outcome::Finite);
        t.add("urdf", "b", &m, &Outcome::Hang);
        assert_eq!(t.total(), 2);
        assert_eq!(t.failures, ["urdf b 3 d  => Hang"]);
        assert!(t.report("URDF").contains("1  HANG"));
    }
}
