//! Reductions whose result does not depend on the order of their terms, so that a sum or a
//! quantile over the particles is the same bits whichever ranks, threads or index order
//! computed its parts (design.md §7: results independent of the decomposition).
//!
//! - [`ExactSum`]: the exact sum of any f64 terms as a fixed-point integer spread over limbs;
//!   merging two partial sums adds their limbs (integer addition: exact, associative and
//!   commutative), so an MPI reduction of the limbs gives the same value in any tree.
//! - [`nth_smallest`]: the exact k-th smallest of values spread over ranks, by radix selection
//!   on their order-preserving bit patterns (eight rounds of a 256-bin histogram, each summed
//!   over the ranks).

/// Bits per limb (each limb holds contributions below 2^`LIMB_BITS` plus carries).
const LIMB_BITS: u32 = 32;
/// Limbs spanning every f64: mantissas of 53 bits at binary exponents −1074 … 971 (2 045
/// bit offsets), three limbs a term.
pub const LIMBS: usize = 2048 / LIMB_BITS as usize + 3;

/// The exact sum of f64 terms (non-finite terms make the value NaN, as a plain sum would
/// give NaN or ±inf: the guard treats both as failed).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExactSum {
    limbs: [i64; LIMBS],
    /// Terms added, for the overflow margin (2^31 terms of one limb each before an i64 could
    /// overflow; [`ExactSum::add`] normalises long before that).
    terms: u32,
    non_finite: bool,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self {
            limbs: [0; LIMBS],
            terms: 0,
            non_finite: false,
        }
    }
}

impl ExactSum {
    /// The empty sum.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add `x` exactly.
    #[inline]
    pub fn add(&mut self, x: f64) {
        if x == 0.0 {
            return;
        }
        if !x.is_finite() {
            self.non_finite = true;
            return;
        }
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as u32;
        let frac = bits & ((1u64 << 52) - 1);
        // x = m · 2^(offset − 1074), m < 2^53.
        let (m, offset) = if exp == 0 {
            (frac, 0u32)
        } else {
            (frac | (1u64 << 52), exp - 1)
        };
        let (limb, shift) = ((offset / LIMB_BITS) as usize, offset % LIMB_BITS);
        let wide = u128::from(m) << shift;
        let mask = (1u128 << LIMB_BITS) - 1;
        let parts = [
            (wide & mask) as i64,
            ((wide >> LIMB_BITS) & mask) as i64,
            (wide >> (2 * LIMB_BITS)) as i64,
        ];
        let neg = x < 0.0;
        for (k, p) in parts.into_iter().enumerate() {
            if neg {
                self.limbs[limb + k] -= p;
            } else {
                self.limbs[limb + k] += p;
            }
        }
        self.terms += 1;
        if self.terms >= 1 << 30 {
            self.normalise();
        }
    }

    /// Add every term of `xs`.
    pub fn extend(&mut self, xs: impl IntoIterator<Item = f64>) {
        for x in xs {
            self.add(x);
        }
    }

    /// Add another partial sum (exact).
    pub fn merge(&mut self, o: &ExactSum) {
        for (a, b) in self.limbs.iter_mut().zip(&o.limbs) {
            *a += b;
        }
        self.non_finite |= o.non_finite;
        self.terms = self.terms.saturating_add(o.terms);
        if self.terms >= 1 << 30 {
            self.normalise();
        }
    }

    /// Carry each limb's overflow into the next one: the same value, each limb but the last
    /// in [0, 2^32).
    fn normalise(&mut self) {
        let mut carry = 0i64;
        for l in self.limbs.iter_mut() {
            let v = *l + carry;
            carry = v >> LIMB_BITS;
            *l = v & ((1i64 << LIMB_BITS) - 1);
        }
        *self.limbs.last_mut().expect("limbs") += carry << LIMB_BITS;
        self.terms = 0;
    }

    /// The limbs and the non-finite flag as integers, for a reduction over ranks (sum each
    /// element; [`ExactSum::from_wire`] reads the result).
    pub fn to_wire(&self) -> Vec<i64> {
        let mut s = self.clone();
        s.normalise();
        let mut w = s.limbs.to_vec();
        w.push(i64::from(self.non_finite));
        w
    }

    /// The sum whose wire form (summed over ranks) is `w`.
    pub fn from_wire(w: &[i64]) -> Self {
        let mut s = Self::default();
        s.limbs.copy_from_slice(&w[..LIMBS]);
        s.non_finite = w[LIMBS] != 0;
        // Up to 2^31 ranks' normalised limbs fit an i64 limb.
        s.terms = 1 << 29;
        s
    }

    /// The sum, rounded to f64 (within an ulp; the same bits for the same exact sum, since
    /// the normalised limbs are unique).
    pub fn value(&self) -> f64 {
        if self.non_finite {
            return f64::NAN;
        }
        let mut s = self.clone();
        s.normalise();
        // The top limb carries the sign: negate the whole number when it is negative.
        let neg = s.limbs[LIMBS - 1] < 0;
        if neg {
            for l in s.limbs.iter_mut() {
                *l = -*l;
            }
            s.normalise();
        }
        // Sum from the most significant limb down: the first three hold 96 bits, more than
        // f64 keeps, and the rest can only move the last bit of a tie.
        let mut v = 0.0f64;
        for k in (0..LIMBS).rev() {
            if s.limbs[k] != 0 {
                let scale = (LIMB_BITS as i32) * k as i32 - 1074;
                v += s.limbs[k] as f64 * 2f64.powi(scale);
            }
        }
        if neg { -v } else { v }
    }
}

/// The order-preserving key of an f64 (`f64::total_cmp`'s order as unsigned integers).
#[inline]
pub fn order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// The value of an order key.
#[inline]
pub fn from_order_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

/// The `k`-th smallest (0-based, in `f64::total_cmp` order) of the values spread over
/// ranks, `local` being this rank's: eight rounds of radix selection on the order keys, each
/// round's 256-bin histogram summed over the ranks by `sum` (in place; the identity on one
/// rank). `total` is the number of values over all ranks and must exceed `k`. Every rank
/// gets the same value.
pub fn nth_smallest(local: &[f64], k: u64, mut sum: impl FnMut(&mut [u64])) -> f64 {
    let keys: Vec<u64> = local.iter().map(|&x| order_key(x)).collect();
    let (mut prefix, mut k) = (0u64, k);
    for round in 0..8u32 {
        let shift = 56 - 8 * round;
        // Keys whose bits above this digit match the prefix found so far.
        let high = if round == 0 {
            0
        } else {
            u64::MAX << (shift + 8)
        };
        let mut hist = [0u64; 256];
        for &key in &keys {
            if key & high == prefix {
                hist[((key >> shift) & 0xff) as usize] += 1;
            }
        }
        sum(&mut hist);
        let mut digit = 255u64;
        for (d, &c) in hist.iter().enumerate() {
            if k < c {
                digit = d as u64;
                break;
            }
            k -= c;
        }
        prefix |= digit << shift;
    }
    from_order_key(prefix)
}

#[cfg(test)]
mod tests {
    use super::*;
    use polydem_core::rng::stream;
    use rand::RngExt as _;

    #[test]
    fn exact_sum_is_order_independent_and_exact() {
        let mut rng = stream(11, "exact");
        // Terms of wildly different magnitudes and signs: a plain sum depends on the order.
        let mut xs: Vec<f64> = vec![1.0];
        // Terms a plain sum loses one by one after the 1, and keeps when summed first.
        xs.extend(std::iter::repeat_n(1e-17, 1000));
        xs.extend((0..5000).map(|k| {
            let e: i32 = rng.random_range(-60..60);
            let s = if k % 3 == 0 { -1.0 } else { 1.0 };
            s * rng.random::<f64>() * 2f64.powi(e)
        }));
        let fwd = {
            let mut s = ExactSum::new();
            s.extend(xs.iter().copied());
            s
        };
        let rev = {
            let mut s = ExactSum::new();
            s.extend(xs.iter().rev().copied());
            s
        };
        // Split in three "ranks", reduced through the wire form.
        let mut wire = vec![0i64; LIMBS + 1];
        for part in xs.chunks(1700) {
            let mut s = ExactSum::new();
            s.extend(part.iter().copied());
            for (a, b) in wire.iter_mut().zip(s.to_wire()) {
                *a += b;
            }
        }
        let split = ExactSum::from_wire(&wire);
        assert_eq!(fwd.value().to_bits(), rev.value().to_bits());
        assert_eq!(fwd.value().to_bits(), split.value().to_bits());
        // A plain sum of the 1 and its small terms depends on the order; the exact one does
        // not, and keeps them all.
        let ys = &xs[..1001];
        let plain: f64 = ys.iter().sum();
        let plain_rev: f64 = ys.iter().rev().sum();
        let mut e = ExactSum::new();
        e.extend(ys.iter().rev().copied());
        assert_eq!(e.value(), 1.0 + 1e-14);
        assert_ne!(
            plain.to_bits(),
            plain_rev.to_bits(),
            "the test needs a sum that depends on the order"
        );
        // Exact: cancelling terms leave exactly the rest (1e30 + 1 − 1e30 = 1).
        let mut c = ExactSum::new();
        c.extend([
            1e30,
            1.0,
            -1e30,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
        ]);
        assert_eq!(c.value(), 1.0);
        let mut t = ExactSum::new();
        t.extend([0.1, 0.2, 0.3]);
        // The exact sum of the three doubles is 0.600000000000000005551…, nearest to the
        // double 0.6 (0.59999999999999997780…): rounded once it is 0.6, where the plain sum
        // left to right rounds twice to 0.6000000000000001.
        assert_eq!(t.value(), 0.6);
        assert_eq!(0.1 + 0.2 + 0.3, 0.6000000000000001);
        let mut n = ExactSum::new();
        n.extend([-2.5, -0.25]);
        assert_eq!(n.value(), -2.75);
        let mut z = ExactSum::new();
        z.add(f64::NAN);
        assert!(z.value().is_nan());
        assert_eq!(ExactSum::new().value(), 0.0);
    }

    #[test]
    fn nth_smallest_matches_a_sort_over_any_split() {
        let mut rng = stream(12, "select");
        let xs: Vec<f64> = (0..3001).map(|_| rng.random::<f64>() * 3.0).collect();
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        for &k in &[0u64, 1, 1500, 2700, 3000] {
            assert_eq!(nth_smallest(&xs, k, |_| {}), sorted[k as usize]);
            // Two ranks: each round's histogram summed over both halves.
            let (a, b) = xs.split_at(1234);
            let got = two_rank_select(a, b, k);
            assert_eq!(got, sorted[k as usize]);
        }
        assert!(order_key(-1.0) < order_key(-0.5));
        assert!(order_key(0.5) < order_key(f64::INFINITY));
        for x in [-3.5, -0.0, 0.0, 1e-310, 2.0, f64::INFINITY] {
            assert_eq!(from_order_key(order_key(x)).to_bits(), x.to_bits());
        }
    }

    /// Radix selection over two "ranks" `a` and `b`, the histograms summed between them.
    fn two_rank_select(a: &[f64], b: &[f64], k: u64) -> f64 {
        let kb: Vec<u64> = b.iter().map(|&x| order_key(x)).collect();
        let mut round = 0u32;
        let mut prefix = 0u64;
        let mut kk = k;
        nth_smallest(a, k, |h| {
            let shift = 56 - 8 * round;
            let high = if round == 0 {
                0
            } else {
                u64::MAX << (shift + 8)
            };
            for &key in &kb {
                if key & high == prefix {
                    h[((key >> shift) & 0xff) as usize] += 1;
                }
            }
            // Follow the selection to know the next round's prefix.
            let mut digit = 255u64;
            for (d, &c) in h.iter().enumerate() {
                if kk < c {
                    digit = d as u64;
                    break;
                }
                kk -= c;
            }
            prefix |= digit << shift;
            round += 1;
        })
    }
}
