//! Simulation scenarios: a TOML file (or flags) naming the model, controller, gains,
//! initial state, reference, disturbance, uncertainty, integrator and metrics — and the
//! requirement and sample classes that `verify synthesize` and `verify certify` use, so
//! that a certificate is a scenario plus sampled perturbations, run through the same code.
//!
//! ```toml
//! name = "case1"
//! model = "paper_robot"
//! duration = 30.0
//!
//! [controller]
//! law = "nftsmc"              # nftsmc | ftc | fxtntsmc
//! observer = "fasmdob"        # fasmdob | fasmdob-fixed-gain | ftdob | none
//! observer_surface = "derivative"  # derivative | as-printed (FASMDOB (9))
//! acceleration = "plant"      # plant | estimated (q̈ fed to FASMDOB; estimated needs sampled mode)
//!
//! [gains]
//! file = "../gains/synthesized_3s.toml"   # optional gain file (relative to this file)
//! [gains.surface]             # overrides of the gain file, or of Table 2 without one;
//! B1 = 0.1                    # keys as in gain files; a number applies to every coordinate
//!
//! [initial]
//! e = [-0.3, 0.3, 0.3]        # or q = [...]; velocities: qd = [...] or ed = [...]
//! qd = [0.0, 0.0, 0.0]
//!
//! [reference]
//! kind = "model"              # the model's default (signals.rs) | paper (44) | harmonic | hold
//! [disturbance]
//! kind = "model"              # model | paper (45) | harmonic | none; `scale` multiplies it,
//! speed = 1.0                 # `speed` multiplies its frequency
//! amplitude_range = [0.5, 1.5]    # certificates sample `scale` from here ...
//! frequency_range = [0.5, 2.0]    # ... and `speed` from here
//! [uncertainty]
//! nominal_factor = 0.8        # H0 = 0.8 H, C0 = 0.8 C
//! nominal_factor_range = [0.7, 1.0]   # certificates sample the factor from here
//! plant_params = { link1_mass = 4.4 }   # URDF numbers of the true plant
//! [simulation]
//! integrator = "rk4"          # rk4 | dopri5 (default: rk4 continuous, dopri5 sampled)
//! dt = 1e-4
//! mode = "continuous"         # continuous | sampled (ZOH at rate_hz)
//!
//! [requirement]               # what synthesize, check and certify aim at
//! budget = 3.0                # settling budget T (s)
//! accuracy = 1e-3             # |e| <= accuracy from T on (rad or m; default 1e-3)
//! torque_limit = "urdf"       # optional: numbers, or the URDF's <limit effort>
//! [initial_set]               # what certificates sample (requirement.rs has the defaults)
//! limits = true               # q(0) within the URDF's joint limits where stated
//! e_box = 1.0                 # |e(0)| <= e_box elsewhere
//! qd_box = 0.1                # |q̇(0)| <= qd_box
//! ```
//!
//! Every table rejects unknown keys; errors name the file, the field and the value.
//! `gains.file` is a gain file in the format of [`crate::gains_file`] (what `verify
//! synthesize` writes and `verify check` reads); a relative path is taken from the
//! scenario file's directory (from the working directory for `--gains` and `--set`), and
//! it is stored as an absolute path, so the scenario copy written next to the results
//! still names it. The `[gains.*]` tables then override single fields of that file, with
//! the gain file's keys ([`crate::gains_file::FIELDS`]), one table of keys for both.
//! Gains not given are Table 2 (observer, surface, reaching law) or the documented
//! defaults of the baselines ([`fxt_control::FtcGains::default_choice`],
//! [`fxt_control::FxtntsmcGains::paper_like`], [`DEFAULT_FTDOB_BOUND`]).
//!
//! Without a scenario file every model has a documented default scenario
//! (`Scenario::default()` for the model, signals resolved by [`signals::resolve`]): the
//! paper's Case 1 for `paper_robot`, the per-coordinate signals of [`signals`] otherwise.

mod errors;
mod gains;
mod load;
pub mod minimum_time;
pub mod requirement;
mod run;
mod schema;
pub mod signals;

pub use errors::{NonFiniteOutput, PerCoord, RunError, ScenarioError};
pub use gains::{default_gains, ResolvedGains};
pub use load::{absolute, apply_set, set_value};
pub use requirement::Requirement;
pub use run::{run, run_model, Experiment, Perturbation, RunOptions, ScenarioRun};
pub use schema::*;
