//! Coarse steps once the run has settled ([`SimConfig::settled_dt`]): the stride and
//! the checkpoint a rollback returns to.

use super::*;

/// The settled-phase step of [`SimConfig::settled_dt`], in fine steps `dt`.
///
/// Coarse steps start once every coordinate has stayed inside its observer and reaching
/// regions for [`Self::DWELL`] coarse steps' worth of time: right at the entry the
/// transient may still be too fast for the coarse step. A coordinate that leaves a region
/// during coarse steps (or a [`CoarseGuard`] limit crossed) rolls the run back to where
/// they began, and the coarse step is put on trial: the stretch up to the exit is re-run at
/// `dt`. If the fine steps leave the regions too, the exit was the transient's, not the
/// coarse step's, and the step stays; if they do not, the step is halved for the rest of
/// the run, down to `dt`. A stretch longer than [`Self::TRIAL`] coarse steps is not
/// re-run on trial (that would cost up to a fine run): the step is halved at once.
///
/// Decisions and reasons. (1) The trial: on SPART's 7-DOF arm with synthesized gains, the
/// exits all came 0.1–0.3 s into the run at the same time whatever the step, i.e. from the
/// transient; halving on every exit left two runs in three at half the step or less and
/// one in fourteen at `dt` for the whole horizon. (2) The step does not grow back after it
/// was halved: regrowth re-tried an unstable step every 0.1 s and each try's transient
/// raised the premise's measured rate (64 runs: 19 false premise violations instead of 5,
/// and 70 % more time).
#[derive(Clone, Copy, Debug)]
pub(super) struct CoarseStride {
    /// `settled_dt / dt`.
    pub(super) max: usize,
    /// The coarse step now (1: fine steps).
    pub(super) current: usize,
    /// Fine steps taken inside every region since the last exit or rollback.
    pub(super) calm: usize,
    /// On trial after a rollback: the fine-grid index of the exit being re-run at `dt`.
    pub(super) trial_until: Option<usize>,
}

impl CoarseStride {
    /// The stride of a fixed-step run on grid `dt`: `settled_dt / dt` fine steps per
    /// coarse step (1 without coarse stepping).
    pub(super) fn for_grid(cfg: &SimConfig, dt: f64) -> Self {
        Self::new(
            cfg.settled_dt
                .map_or(1, |h| ((h / dt).round() as usize).max(1)),
        )
    }

    /// Time inside the regions before coarse steps start, in units of `settled_dt`.
    pub(super) const DWELL: usize = 10;
    /// The longest coarse stretch re-run at `dt` on trial, in coarse steps.
    pub(super) const TRIAL: usize = 100;

    pub(super) fn new(max: usize) -> Self {
        Self {
            max,
            current: max,
            calm: 0,
            trial_until: None,
        }
    }

    pub(super) fn current(&self) -> usize {
        self.current
    }

    /// Whether the next step may be coarse (the caller adds: every coordinate inside).
    pub(super) fn coarse(&self) -> bool {
        self.current > 1 && self.trial_until.is_none() && self.calm >= Self::DWELL * self.max
    }

    /// Records `n` fine steps taken, reaching fine-grid index `k` inside every region (and
    /// within the guard) or not.
    pub(super) fn advanced(&mut self, n: usize, k: usize, inside: bool) {
        self.calm = if inside { self.calm + n } else { 0 };
        match self.trial_until {
            // The fine steps left too: the exit was the transient's; the step stays.
            Some(_) if !inside => self.trial_until = None,
            // The fine steps passed the exit inside: the coarse step caused it.
            Some(until) if k >= until => {
                self.trial_until = None;
                self.halve();
            }
            _ => {}
        }
    }

    /// After a rollback from fine-grid index `exit` to `from`: the trial, or half the step.
    pub(super) fn rolled_back(&mut self, from: usize, exit: usize) {
        self.calm = 0;
        if exit - from <= Self::TRIAL * self.current {
            self.trial_until = Some(exit);
        } else {
            self.halve();
        }
    }

    pub(super) fn halve(&mut self) {
        self.current = (self.current / 2).max(1);
    }
}

/// Where coarse stepping began ([`SimConfig::settled_dt`]): the fine-grid index, the
/// state and the monitor's bookkeeping.
pub(super) struct Checkpoint<const N: usize, X> {
    pub(super) k: usize,
    pub(super) y: SimState<N, X>,
    pub(super) acc: MetricsAccumulator<N>,
    pub(super) records: usize,
    pub(super) next_record: f64,
}
