//! Particle size distributions for polydem, with MFiX's semantics and exact properties.
//!
//! - [`Psd`]: normal, log-normal (by physical mean and stdev), monodisperse, uniform and
//!   tabulated (custom) distributions, truncated to [min, max] as MFiX truncates (redraw,
//!   never clip), number basis. Exact pdf, cdf, quantile, moments, mean volume, d10/d50/d90,
//!   d32, d43.
//! - [`Sampler`]: allocation-free sampling; inverse CDF for narrow windows.
//! - [`basis::mass_to_number`]: the one conversion from mass-basis data.
//! - [`mfix`]: custom PSD files (read with every rule checked, write, `IC_PSD_0002_0001.txt`).
//! - [`fit`]: maximum-likelihood fits with standard errors, KS and AIC.
//! - [`PsdSpec`]: the one-line text form shared by the binaries and scene files.

pub mod basis;
pub mod dist;
pub mod error;
pub mod fit;
pub mod mfix;
pub mod sample;
pub mod spec;
pub mod special;

pub use basis::Basis;
pub use dist::{Psd, Shape, Table, lognormal_params};
pub use error::PsdError;
pub use sample::Sampler;
pub use spec::{PsdSpec, SpecKind};

/// Format a real in the shortest round-trip form, always as a float (`0.002`, `1.0`).
pub fn fmt_real(v: f64) -> String {
    let mut b = ryu::Buffer::new();
    b.format(v).to_owned()
}
