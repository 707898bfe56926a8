//! How much to seed: exactly one of solids fraction, particle count or total mass.

use crate::error::{QuantityKind, SeedError};

/// How much of a phase to seed (MFiX `IC_EP_S`, `IC_DES_NP`, `IC_DES_SM`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Solids volume fraction of the region's volume (inside the geometry), in [0, 1).
    SolidsFraction(f64),
    /// Number of particles.
    Count(u64),
    /// Total solids mass, kg, of particles of density `density` (kg/m³).
    Mass {
        /// Total mass, kg.
        total: f64,
        /// Particle density, kg/m³.
        density: f64,
    },
}

impl Quantity {
    /// Build from optional settings, exactly one of which must be given (MFiX Error 1005).
    /// `density` (kg/m³) is required with `mass`.
    ///
    /// # Errors
    /// [`SeedError::NoQuantity`], [`SeedError::SeveralQuantities`], and the range errors of
    /// [`Quantity::validate`]; [`SeedError::BadDensity`] when mass is given without a
    /// valid density.
    pub fn from_options(
        solids_fraction: Option<f64>,
        count: Option<u64>,
        mass: Option<f64>,
        density: Option<f64>,
    ) -> Result<Self, SeedError> {
        let mut given = Vec::new();
        if solids_fraction.is_some() {
            given.push("solids fraction");
        }
        if count.is_some() {
            given.push("count");
        }
        if mass.is_some() {
            given.push("mass");
        }
        if given.len() > 1 {
            return Err(SeedError::SeveralQuantities {
                given: given.join(", "),
            });
        }
        let q = match (solids_fraction, count, mass) {
            (Some(f), None, None) => Quantity::SolidsFraction(f),
            (None, Some(n), None) => Quantity::Count(n),
            (None, None, Some(m)) => Quantity::Mass {
                total: m,
                density: density.ok_or(SeedError::BadDensity { value: f64::NAN })?,
            },
            _ => return Err(SeedError::NoQuantity),
        };
        q.validate()?;
        Ok(q)
    }

    /// Check the ranges.
    ///
    /// # Errors
    /// [`SeedError::SolidsFractionOutOfRange`], [`SeedError::BadMass`],
    /// [`SeedError::BadDensity`].
    pub fn validate(&self) -> Result<(), SeedError> {
        match *self {
            Quantity::SolidsFraction(f) if !(0.0..1.0).contains(&f) => {
                Err(SeedError::SolidsFractionOutOfRange { value: f })
            }
            Quantity::Mass { total, .. } if !(total.is_finite() && total >= 0.0) => {
                Err(SeedError::BadMass { value: total })
            }
            Quantity::Mass { density, .. } if !(density.is_finite() && density > 0.0) => {
                Err(SeedError::BadDensity { value: density })
            }
            _ => Ok(()),
        }
    }

    /// Which kind of quantity this is.
    pub fn kind(&self) -> QuantityKind {
        match self {
            Quantity::SolidsFraction(_) => QuantityKind::SolidsFraction,
            Quantity::Count(_) => QuantityKind::Count,
            Quantity::Mass { .. } => QuantityKind::Mass,
        }
    }

    /// The density, when the quantity carries one.
    pub fn density(&self) -> Option<f64> {
        match *self {
            Quantity::Mass { density, .. } => Some(density),
            _ => None,
        }
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Quantity::SolidsFraction(x) => write!(f, "solids fraction {x}"),
            Quantity::Count(n) => write!(f, "{n} particles"),
            Quantity::Mass { total, density } => write!(f, "mass {total} kg at {density} kg/m^3"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exactly_one_quantity() {
        assert!(matches!(
            Quantity::from_options(Some(0.1), Some(5), None, None),
            Err(SeedError::SeveralQuantities { .. })
        ));
        assert!(matches!(
            Quantity::from_options(None, None, None, None),
            Err(SeedError::NoQuantity)
        ));
        assert!(matches!(
            Quantity::from_options(None, None, Some(1.0), None),
            Err(SeedError::BadDensity { .. })
        ));
        assert!(matches!(
            Quantity::from_options(Some(1.5), None, None, None),
            Err(SeedError::SolidsFractionOutOfRange { .. })
        ));
        assert!(matches!(
            Quantity::from_options(None, None, Some(-1.0), Some(2500.0)),
            Err(SeedError::BadMass { .. })
        ));
        assert_eq!(
            Quantity::from_options(None, Some(7), None, None).unwrap(),
            Quantity::Count(7)
        );
    }
}
