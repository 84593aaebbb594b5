//! The report of `rspm reproduce`: its tables and prose ([`markdown`]), its figures
//! ([`figures`], also the drawing the sweep's figures share) and the paper's published
//! numbers and claims, checked on our runs ([`paper`]).

pub mod figures;
pub mod markdown;
pub mod paper;
