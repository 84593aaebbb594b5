//! The studies' tests: `rspm reproduce`'s runs and report, the fault study, the gain curves, the f32 runs,
//! the replay page's data and the sweep files.

mod faults;
mod gains;
mod identification;
mod precision;
mod replay;
mod suite;
mod sweep;
