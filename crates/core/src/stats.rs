//! Sample statistics of a set of values (count, mean, standard deviation, range), e.g. the
//! diameters of one phase ([`crate::ParticleTable::diameter_stats`]) that a run's summary
//! sets beside its PSD's exact moments.

/// Count, mean, sample standard deviation and range of a non-empty set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleStats {
    /// How many values.
    pub count: usize,
    /// Arithmetic mean: the values summed in order, divided by the count.
    pub mean: f64,
    /// Sample standard deviation, √(Σ (x − mean)² / (n − 1)); 0 for a single value.
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl SampleStats {
    /// The statistics of `values` (in their order), or None when there is none.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let sd =
            (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let (min, max) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        Some(SampleStats {
            count: values.len(),
            mean,
            sd,
            min,
            max,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_a_small_set_match_hand_computed_values() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, Σ (x − 5)² = 32, sample variance 32 / 7. Every
        // term and partial sum is a small integer, exact in binary, so the mean is exactly 5
        // and the sd is √(32/7) with only the division and the root rounded.
        let s = SampleStats::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.count, 8);
        assert_eq!(s.mean, 5.0);
        assert_eq!(s.sd, (32.0_f64 / 7.0).sqrt());
        assert_eq!((s.min, s.max), (2.0, 9.0));
    }

    #[test]
    fn one_value_has_zero_spread_and_none_has_no_stats() {
        let s = SampleStats::of(&[1.5e-3]).unwrap();
        assert_eq!(
            (s.count, s.mean, s.sd, s.min, s.max),
            (1, 1.5e-3, 0.0, 1.5e-3, 1.5e-3)
        );
        assert_eq!(SampleStats::of(&[]), None);
    }

    #[test]
    fn negative_values_keep_their_range() {
        let s = SampleStats::of(&[-3.0, -1.0]).unwrap();
        assert_eq!((s.min, s.max, s.mean), (-3.0, -1.0, -2.0));
        // Σ (x − mean)² = 2 over n − 1 = 1: sd √2.
        assert_eq!(s.sd, 2.0_f64.sqrt());
    }
}
