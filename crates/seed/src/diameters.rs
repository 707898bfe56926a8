//! Where the diameters come from: a size distribution sampled on a named random stream, or a
//! stream of given diameters (the output of `psd-sample` piped in).

use polydem_core::csv_schema::CsvError;
use polydem_core::rng::StreamRng;

use crate::error::SeedError;
use crate::quantity::Quantity;

/// A number-basis size distribution the seeder can sample.
///
/// Implemented for `polydem_psd::Psd`; tests may implement it for closed-form laws.
pub trait SizeDistribution {
    /// Largest diameter that can be drawn, m (sets the lattice pitch, as MFiX's PSD max).
    fn max_diameter(&self) -> f64;
    /// Exact mean particle volume `π/6·E[d³]`, m³ (converts fraction or mass to a count).
    fn mean_volume(&self) -> f64;
    /// Draw one diameter, m.
    fn sample_diameter(&self, rng: &mut StreamRng) -> f64;
}

/// Where a phase's diameters come from.
pub enum Diameters<'a> {
    /// Sample `dist` on `rng` (a named stream, e.g. `rng::stream(seed, "seed/psd/1")`).
    ///
    /// The count is MFiX's: `floor(φ V / V̄)` or `floor(M / (ρ V̄))` with the exact mean
    /// volume `V̄`, so it is exact to one particle; the pitch comes from the distribution's
    /// maximum.
    Sampled {
        /// The distribution.
        dist: &'a dyn SizeDistribution,
        /// Its random stream.
        rng: &'a mut StreamRng,
    },
    /// Take diameters from a stream, in order.
    ///
    /// For a count, the first `N` are taken. For a solids fraction or a mass, diameters are
    /// taken until the accumulated particle volume (or mass) first reaches the target: the
    /// result is the smallest such prefix, so it exceeds the target by less than one
    /// particle. The pitch comes from `d_max` when given (a diameter above it is an error),
    /// otherwise from the largest diameter taken.
    Stream {
        /// The diameters (m), e.g. a [`polydem_core::csv_schema::DiameterReader`].
        iter: &'a mut dyn Iterator<Item = Result<f64, CsvError>>,
        /// Largest diameter the stream may hold, m, if known beforehand.
        d_max: Option<f64>,
    },
}

/// Volume of a sphere of diameter `d`.
#[inline]
pub(crate) fn sphere_volume(d: f64) -> f64 {
    std::f64::consts::FRAC_PI_6 * d * d * d
}

/// Diameters taken from a stream for a quantity.
pub(crate) struct Taken {
    pub(crate) ds: Vec<f64>,
    pub(crate) d_max: f64,
}

/// Take diameters from `iter` for `quantity` in a region of volume `region_volume`.
/// `limit(d)` is an upper bound on the number of sites with pitch set by `d`: taking more
/// than that means the region cannot hold them, reported as `Err(Ok(n))` with the count taken.
pub(crate) fn take_stream(
    iter: &mut dyn Iterator<Item = Result<f64, CsvError>>,
    given_max: Option<f64>,
    quantity: &Quantity,
    region_volume: f64,
    limit: &dyn Fn(f64) -> u64,
) -> Result<Result<Taken, (Vec<f64>, f64)>, SeedError> {
    let mut ds = Vec::new();
    let mut running_max = 0.0f64;
    let (target, per_volume) = match *quantity {
        Quantity::SolidsFraction(f) => (f * region_volume, 1.0),
        Quantity::Mass { total, density } => (total, density),
        Quantity::Count(_) => (0.0, 0.0),
    };
    let mut acc = 0.0;
    let mut cached = (f64::NAN, 0u64);
    loop {
        let done = match *quantity {
            Quantity::Count(n) => ds.len() as u64 >= n,
            _ => acc >= target,
        };
        if done {
            break;
        }
        let index = ds.len() as u64;
        let Some(item) = iter.next() else {
            let taken = ds.len() as u64;
            let (more_diameters, more_amount) = match *quantity {
                Quantity::Count(n) => (n - taken, 0.0),
                _ => {
                    let missing = target - acc;
                    let per = if taken > 0 {
                        acc / taken as f64
                    } else {
                        f64::NAN
                    };
                    let est = if per.is_finite() && per > 0.0 {
                        (missing / per).ceil().max(1.0) as u64
                    } else {
                        1
                    };
                    (est, missing)
                }
            };
            return Err(SeedError::StreamExhausted {
                kind: quantity.kind(),
                taken,
                more_diameters,
                more_amount,
            });
        };
        let d = item?;
        if !(d.is_finite() && d > 0.0) {
            return Err(SeedError::BadDiameter { index, value: d });
        }
        if let Some(m) = given_max
            && d > m
        {
            return Err(SeedError::DiameterAboveMax { index, d, d_max: m });
        }
        running_max = running_max.max(d);
        acc += per_volume * sphere_volume(d);
        ds.push(d);
        let bound_d = given_max.unwrap_or(running_max);
        // The bound changes only with the running maximum (rarely): cache it.
        if bound_d != cached.0 {
            cached = (bound_d, limit(bound_d));
        }
        if ds.len() as u64 > cached.1 {
            return Ok(Err((ds, bound_d)));
        }
    }
    let d_max = given_max.unwrap_or(running_max);
    Ok(Ok(Taken { ds, d_max }))
}

/// The MFiX count for a sampled distribution of mean volume `mean_volume`.
pub(crate) fn sampled_count(quantity: &Quantity, region_volume: f64, mean_volume: f64) -> u64 {
    let n = match *quantity {
        Quantity::Count(n) => return n,
        Quantity::SolidsFraction(f) => (f * region_volume / mean_volume).floor(),
        Quantity::Mass { total, density } => (total / (density * mean_volume)).floor(),
    };
    // `as` saturates: an absurd request becomes u64::MAX and fails the capacity check.
    n as u64
}
