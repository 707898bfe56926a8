//! Lattices: simple cubic and hexagonal close packed, with clearance, space factors and
//! bounded randomness.
//!
//! Geometry (mfix-semantics §2.3–2.5, in the lattice's own frame `(a, h, b)`: `h` points
//! against gravity, `a` and `b` are horizontal). With `d` the largest diameter that can
//! occur, `s` the clearance and `f_k` the space factor of axis `k`, the padded radius is
//! `R_k = d (1 + s f_k) / 2`.
//!
//! - Cubic: site `(i, j, k)` at `(2R_a i, 2R_h j, 2R_b k)`.
//! - Hexagonal (MFiX `HEXA`): each layer is a triangular lattice (rows along `a` at pitch
//!   `2R_a`, rows `√3 R_b` apart in `b`, odd rows shifted by `R_a`); layers are
//!   `2√(2/3) R_h` apart along `h` and odd layers are shifted by `(R_a, √3 R_b / 3)` onto
//!   the triangle centroids (ABAB stacking, HCP). With equal factors every nearest
//!   neighbour sits at exactly `2R`.
//!
//! Randomness `r ∈ [0, 1]` with per-axis factors `g_k` moves each site by a uniform offset
//! in `[−w_k, w_k)` with MFiX's amplitude `w_k = β r s d g_k / 2` (`β = 1` cubic, `½` hex,
//! §2.7). MFiX does not scale `w` with the space factors, so with `f_k < 1` its offsets can
//! make neighbours overlap; here `w` is then scaled down by the largest `λ ≤ 1` for which
//! [`Lattice::min_distance_bound`] proves that no two sites can come closer than `d`.

use crate::error::SeedError;

/// Which lattice to seed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LatticeKind {
    /// Simple cubic (MFiX `CUBIC`): packs π/6 ≈ 0.5236 of the lattice volume.
    Cubic,
    /// Hexagonal close packed, ABAB layers stacked against gravity (MFiX `HEXA`, its
    /// default): packs π/(3√2) ≈ 0.7405 of the lattice volume.
    #[default]
    Hex,
}

impl std::str::FromStr for LatticeKind {
    type Err = SeedError;

    /// Parse `cubic` or `hex` (also `hexa`, `hcp`), case-insensitively.
    ///
    /// # Errors
    /// [`SeedError::UnknownLattice`] for any other name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "cubic" | "sc" => Ok(LatticeKind::Cubic),
            "hex" | "hexa" | "hcp" => Ok(LatticeKind::Hex),
            _ => Err(SeedError::UnknownLattice { name: s.to_owned() }),
        }
    }
}

impl std::fmt::Display for LatticeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LatticeKind::Cubic => "cubic",
            LatticeKind::Hex => "hex",
        })
    }
}

/// Validated lattice settings (MFiX `IC_DES_LATTICE`, `IC_DES_SPACING`,
/// `IC_DES_SPACE_FACTOR_X/Y/Z`, `IC_DES_RAND`, `IC_DES_RAND_FACTOR_X/Y/Z`).
///
/// Factors are given per world axis `x, y, z`; with gravity along a coordinate axis they
/// map onto the lattice axes; with tilted gravity they must be equal on all axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeParams {
    kind: LatticeKind,
    spacing: f64,
    space_factor: [f64; 3],
    randomness: f64,
    rand_factor: [f64; 3],
}

impl Default for LatticeParams {
    /// MFiX's defaults: hex, spacing 0.05, factors 1, no randomness.
    fn default() -> Self {
        LatticeParams {
            kind: LatticeKind::Hex,
            spacing: 0.05,
            space_factor: [1.0; 3],
            randomness: 0.0,
            rand_factor: [1.0; 3],
        }
    }
}

const AXES: [char; 3] = ['x', 'y', 'z'];

impl LatticeParams {
    /// Lattice `kind` with clearance `spacing` (a fraction of the largest diameter),
    /// per-axis `space_factor` (scaling the clearance), `randomness` in [0, 1] and per-axis
    /// `rand_factor` in [0, 1].
    ///
    /// # Errors
    /// [`SeedError::SpacingOutOfRange`] (negative, non-finite or > 100),
    /// [`SeedError::SpaceFactorOutOfRange`], [`SeedError::RandomnessOutOfRange`],
    /// [`SeedError::RandFactorOutOfRange`].
    pub fn new(
        kind: LatticeKind,
        spacing: f64,
        space_factor: [f64; 3],
        randomness: f64,
        rand_factor: [f64; 3],
    ) -> Result<Self, SeedError> {
        if !(spacing.is_finite() && (0.0..=100.0).contains(&spacing)) {
            return Err(SeedError::SpacingOutOfRange { value: spacing });
        }
        for (k, &f) in space_factor.iter().enumerate() {
            if !(f.is_finite() && (0.0..=100.0).contains(&f)) {
                return Err(SeedError::SpaceFactorOutOfRange {
                    axis: AXES[k],
                    value: f,
                });
            }
        }
        if !(0.0..=1.0).contains(&randomness) {
            return Err(SeedError::RandomnessOutOfRange { value: randomness });
        }
        for (k, &g) in rand_factor.iter().enumerate() {
            if !(0.0..=1.0).contains(&g) {
                return Err(SeedError::RandFactorOutOfRange {
                    axis: AXES[k],
                    value: g,
                });
            }
        }
        Ok(LatticeParams {
            kind,
            spacing,
            space_factor,
            randomness,
            rand_factor,
        })
    }

    /// MFiX's defaults with another lattice kind.
    pub fn of_kind(kind: LatticeKind) -> Self {
        LatticeParams {
            kind,
            ..Default::default()
        }
    }

    /// The lattice kind.
    pub fn kind(&self) -> LatticeKind {
        self.kind
    }
    /// Clearance as a fraction of the largest diameter.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }
    /// Space factors per world axis.
    pub fn space_factor(&self) -> [f64; 3] {
        self.space_factor
    }
    /// Randomness in [0, 1].
    pub fn randomness(&self) -> f64 {
        self.randomness
    }
    /// Randomness factors per world axis.
    pub fn rand_factor(&self) -> [f64; 3] {
        self.rand_factor
    }
}

/// √(8/3): layer spacing of HCP in units of R.
pub(crate) const HCP_LAYER: f64 = 1.632_993_161_855_452;
/// √3: row spacing of a triangular layer in units of R.
pub(crate) const SQRT3: f64 = 1.732_050_807_568_877_2;

/// A lattice in its own frame `(a, h, b)` (index 0 = a, 1 = h, 2 = b), sized for diameter
/// `d_max`, with its jitter amplitude proven safe.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// The kind.
    pub kind: LatticeKind,
    /// Largest diameter that can occur, m.
    pub d_max: f64,
    /// Padded radius per lattice axis `(a, h, b)`, m.
    pub r: [f64; 3],
    /// Half-width of the uniform random offset per lattice axis, m.
    pub jitter: [f64; 3],
    /// Factor (≤ 1) by which MFiX's jitter amplitude was reduced to stay overlap-free.
    pub jitter_scale: f64,
}

impl Lattice {
    /// Build a lattice for `d_max` from `params`, whose factors are already mapped to the
    /// lattice axes `(a, h, b)` (`space`, `rand`).
    pub(crate) fn new(
        kind: LatticeKind,
        d_max: f64,
        spacing: f64,
        space: [f64; 3],
        randomness: f64,
        rand: [f64; 3],
    ) -> Self {
        let r = space.map(|f| 0.5 * d_max * (1.0 + spacing * f));
        let beta = match kind {
            LatticeKind::Cubic => 1.0,
            LatticeKind::Hex => 0.5,
        };
        let w_mfix = rand.map(|g| 0.5 * beta * randomness * spacing * d_max * g);
        let mut lat = Lattice {
            kind,
            d_max,
            r,
            jitter: w_mfix,
            jitter_scale: 1.0,
        };
        if w_mfix.iter().any(|&w| w > 0.0) && lat.min_distance_bound(w_mfix) < d_max {
            // Bisection on λ: the bound is non-increasing in λ and safe at λ = 0 (every
            // lattice distance is ≥ 2 min R ≥ d_max).
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if lat.min_distance_bound(w_mfix.map(|w| w * mid)) >= d_max {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lat.jitter = w_mfix.map(|w| w * lo);
            lat.jitter_scale = lo;
        }
        lat
    }

    /// Site `(i, j, k)` (i along `a`, j the layer along `h`, k the row along `b`) relative to
    /// the lattice origin, in the lattice frame.
    #[inline]
    pub fn site(&self, i: i64, j: i64, k: i64) -> [f64; 3] {
        let [ra, rh, rb] = self.r;
        match self.kind {
            LatticeKind::Cubic => [
                2.0 * ra * i as f64,
                2.0 * rh * j as f64,
                2.0 * rb * k as f64,
            ],
            LatticeKind::Hex => {
                let sa = (j + k).rem_euclid(2) as f64;
                let sb = j.rem_euclid(2) as f64 / 3.0;
                [
                    ra * (2.0 * i as f64 + sa),
                    rh * HCP_LAYER * j as f64,
                    rb * SQRT3 * (k as f64 + sb),
                ]
            }
        }
    }

    /// The periods of the lattice along `(a, h, b)`: their product is the volume per site
    /// (`8R³` cubic, `4√2 R³` hex with equal radii).
    pub fn periods(&self) -> [f64; 3] {
        let [ra, rh, rb] = self.r;
        match self.kind {
            LatticeKind::Cubic => [2.0 * ra, 2.0 * rh, 2.0 * rb],
            LatticeKind::Hex => [2.0 * ra, HCP_LAYER * rh, SQRT3 * rb],
        }
    }

    /// A lower bound on the distance between any two distinct sites when each is moved by
    /// at most `w_k` along axis `k`: the minimum over site differences `e` of
    /// `√Σ_k max(0, |e_k| − 2 w_k)²`. Differences longer than `d_max + 2|w|` cannot get
    /// closer than `d_max` and are not enumerated.
    pub fn min_distance_bound(&self, w: [f64; 3]) -> f64 {
        let wn = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let cutoff = self.d_max + 2.0 * wn;
        let p = self.periods();
        let n = p.map(|pk| (cutoff / pk).ceil() as i64 + 1);
        let mut best = f64::INFINITY;
        // Hex is not a Bravais lattice: differences depend on the parity of the reference
        // site's layer and row, so take all four parities as references.
        let refs: &[(i64, i64)] = match self.kind {
            LatticeKind::Cubic => &[(0, 0)],
            LatticeKind::Hex => &[(0, 0), (0, 1), (1, 0), (1, 1)],
        };
        for &(j0, k0) in refs {
            let o = self.site(0, j0, k0);
            for dj in -n[1]..=n[1] {
                for dk in -n[2]..=n[2] {
                    for di in -n[0]..=n[0] {
                        if di == 0 && dj == 0 && dk == 0 {
                            continue;
                        }
                        let q = self.site(di, j0 + dj, k0 + dk);
                        let mut s2 = 0.0;
                        for c in 0..3 {
                            let g = ((q[c] - o[c]).abs() - 2.0 * w[c]).max(0.0);
                            s2 += g * g;
                        }
                        best = best.min(s2.sqrt());
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_names() {
        assert_eq!("HEXA".parse::<LatticeKind>().unwrap(), LatticeKind::Hex);
        assert_eq!("hcp".parse::<LatticeKind>().unwrap(), LatticeKind::Hex);
        assert_eq!("Cubic".parse::<LatticeKind>().unwrap(), LatticeKind::Cubic);
        assert!(matches!(
            "fcc".parse::<LatticeKind>(),
            Err(SeedError::UnknownLattice { .. })
        ));
    }

    #[test]
    fn hex_nearest_neighbours_are_exactly_two_r() {
        // Equal factors: the 12 HCP neighbours of every site sit at 2R (mfix-semantics §2.5).
        let lat = Lattice::new(LatticeKind::Hex, 1.0, 0.0, [1.0; 3], 0.0, [1.0; 3]);
        for (j0, k0) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let o = lat.site(0, j0, k0);
            let mut close = 0;
            for dj in -2..=2 {
                for dk in -2..=2 {
                    for di in -2..=2 {
                        if (di, dj, dk) == (0, 0, 0) {
                            continue;
                        }
                        let q = lat.site(di, j0 + dj, k0 + dk);
                        let d =
                            ((q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2) + (q[2] - o[2]).powi(2))
                                .sqrt();
                        assert!(d > 1.0 - 1e-12, "distance {d} below 2R");
                        if (d - 1.0).abs() < 1e-12 {
                            close += 1;
                        }
                    }
                }
            }
            assert_eq!(close, 12, "parity ({j0},{k0})");
        }
        // Volume per site 4√2 R³ (R = 1/2 here) = √2/2.
        let p = lat.periods();
        assert!((p[0] * p[1] * p[2] - 2f64.sqrt() / 2.0).abs() < 1e-14);
    }

    /// The bound is tight: for the nearest neighbours, moving both sites to the corners of
    /// their offset boxes that face each other realises it exactly (the offsets here are
    /// smaller than every non-zero axis separation, so each term is attained).
    #[test]
    fn distance_bound_is_attained_by_facing_corners() {
        for kind in [LatticeKind::Cubic, LatticeKind::Hex] {
            for (space, w) in [
                ([1.0, 1.0, 1.0], [1e-5, 2e-5, 1.5e-5]),
                ([0.5, 2.0, 1.0], [3e-6, 1e-5, 0.0]),
            ] {
                let lat = Lattice::new(kind, 1e-3, 0.1, space, 0.0, [1.0; 3]);
                let bound = lat.min_distance_bound(w);
                let mut best = f64::INFINITY;
                for (j0, k0) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let o = lat.site(0, j0, k0);
                    for dj in -1..=1 {
                        for dk in -1..=1 {
                            for di in -1..=1 {
                                if (di, dj, dk) == (0, 0, 0) {
                                    continue;
                                }
                                let q = lat.site(di, j0 + dj, k0 + dk);
                                let mut s2 = 0.0;
                                for c in 0..3 {
                                    // Each site moves by w toward the other; along an
                                    // axis where they are level both move the same way.
                                    let e = q[c] - o[c];
                                    let moved = if e == 0.0 {
                                        0.0
                                    } else {
                                        e - 2.0 * w[c] * e.signum()
                                    };
                                    assert!(e == 0.0 || e.abs() >= 2.0 * w[c]);
                                    s2 += moved * moved;
                                }
                                best = best.min(s2.sqrt());
                            }
                        }
                    }
                }
                assert!((best - bound).abs() < 1e-15, "{kind}: {best} vs {bound}");
                assert!(bound < lat.min_distance_bound([0.0; 3]));
            }
        }
    }

    #[test]
    fn mfix_amplitude_is_safe_with_unit_factors_and_reduced_otherwise() {
        for kind in [LatticeKind::Cubic, LatticeKind::Hex] {
            let lat = Lattice::new(kind, 1e-3, 0.05, [1.0; 3], 1.0, [1.0; 3]);
            // MFiX's own amplitude with unit factors is safe (§2.7), up to round-off in the
            // cubic case where the bound is exactly d at λ = 1.
            assert!(
                lat.jitter_scale > 1.0 - 1e-9,
                "{kind}: {}",
                lat.jitter_scale
            );
            // A zero space factor leaves no gap along that axis: MFiX would overlap.
            let lat = Lattice::new(kind, 1e-3, 0.05, [1.0, 0.0, 1.0], 1.0, [1.0; 3]);
            assert!(lat.jitter_scale < 1.0, "{kind}: {}", lat.jitter_scale);
            assert!(lat.min_distance_bound(lat.jitter) >= 1e-3);
        }
    }
}
