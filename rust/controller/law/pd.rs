//! `u = -K W s`: the robust law (7) without its robust term, a baseline.

use super::ControlLaw;

/// The PD baseline: nothing beyond `-K W s`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pd;

impl ControlLaw for Pd {}
