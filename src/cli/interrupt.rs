//! SIGINT (Ctrl-C) and SIGTERM during `trajswarm plan`. The first signal asks the run to stop:
//! the planner's observer sees [`Interrupt::requested`] after the current generation, the run
//! ends there, its outputs are written (front.json marked `"interrupted": true`, and the
//! checkpoint with `--checkpoint`), and `plan` exits with [`EXIT_INTERRUPTED`]. A second
//! signal ends the process at once, with the same status, writing nothing more (the files
//! already in place stay whole: every output is written atomically).
//!
//! The library knows nothing of signals: it is handed a stop decision per generation
//! ([`crate::planner::plan_with`]).
//!
//! For tests, the environment variable `TRAJSWARM_INTERRUPT_AT=N` acts as a signal that arrives
//! during generation `N` (the run stops after it), so that an interrupt lands at a known
//! generation.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

use crate::error::{Error, Result};

/// Exit status of an interrupted `plan` (128 + SIGINT, the shell's convention for Ctrl-C).
pub const EXIT_INTERRUPTED: u8 = 130;

/// The environment variable that stops a run after a given generation, as a signal would.
const AT_GENERATION_ENV: &str = "TRAJSWARM_INTERRUPT_AT";

/// Whether a stop was asked for (by a signal, or by [`AT_GENERATION_ENV`]).
pub struct Interrupt {
    flag: Arc<AtomicBool>,
    at_generation: Option<usize>,
}

impl Interrupt {
    /// Installs the handlers of SIGINT and SIGTERM for the rest of the process: the first sets
    /// the flag, a second (the flag set) exits with [`EXIT_INTERRUPTED`] at once.
    pub fn install() -> Result<Self> {
        let flag = Arc::new(AtomicBool::new(false));
        let register = |signal| -> std::io::Result<()> {
            // the exit is registered first, so that it sees the flag before this signal sets it
            signal_hook::flag::register_conditional_shutdown(
                signal,
                i32::from(EXIT_INTERRUPTED),
                Arc::clone(&flag),
            )?;
            signal_hook::flag::register(signal, Arc::clone(&flag))?;
            Ok(())
        };
        for signal in [SIGINT, SIGTERM] {
            register(signal).map_err(|e| {
                Error::invalid("signal handler", format!("cannot be installed: {e}"))
            })?;
        }
        let at_generation = std::env::var(AT_GENERATION_ENV)
            .ok()
            .and_then(|v| v.parse().ok());
        Ok(Self {
            flag,
            at_generation,
        })
    }

    /// Whether the run should stop now that `generation` is done (0: the initial swarm). Once
    /// asked for, a stop stays asked for (the runs after it stop at once).
    pub fn requested(&self, generation: usize) -> bool {
        if self.at_generation.is_some_and(|g| generation >= g) {
            self.flag.store(true, Ordering::SeqCst);
        }
        self.received()
    }

    /// Whether a stop has been asked for.
    pub fn received(&self) -> bool {
        self.flag.load(Ordering::SeqCst)
    }
}
