//! The studies of rspm: the paper's reproduction with its report ([`reproduce`]), sweeps over many perturbed robots ([`sweep`]), self-contained 3D replays
//! of runs ([`replay`]), the fault study of the safety supervisor ([`faults`]) and the
//! validation of identification against a robot the fit never sees ([`identification`]).
//!
//! It depends on the experiment and model layers, the runtime and the simulator; only the
//! `rspm` command sits above it.

mod error;
pub mod faults;
pub mod identification;
pub mod plot;
pub mod replay;

pub mod reproduce;
pub mod sweep;
pub use error::{Context, Error};
