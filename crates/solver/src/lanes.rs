//! Lanes of f64 for the vectorised contact kernel: a thin, safe layer over `pulp`'s [`Simd`]
//! tokens with the operators the contact laws use, and 3-vectors of lanes that perform
//! exactly nalgebra's operations in nalgebra's order (dot = (a + b) + c, the usual cross
//! product), so each lane's result is bit for bit the scalar law's.
//!
//! Rules that keep the lanes equal to the scalar code (kernel.md): no fused multiply-add
//! (Rust never contracts `a * b + c`), IEEE `sqrt` and division only, and every branch of the
//! scalar law written as a [`M::select`] of both sides, computed on all lanes.
//! `f64::max(x, 0.0)` becomes `select(x > 0, x, 0)`, which is the same for every input the
//! laws see (a NaN gives 0 in both; `-0.0` never arises: `a - a` and `0.5 + y` round to `+0.0`).

use std::ops::{Add, Div, Mul, Neg, Sub};

use pulp::Simd;

/// One f64 per lane.
#[derive(Clone, Copy, Debug)]
pub struct F<S: Simd> {
    s: S,
    v: S::f64s,
}

/// One comparison result per lane.
#[derive(Clone, Copy, Debug)]
pub struct M<S: Simd> {
    s: S,
    m: S::m64s,
}

impl<S: Simd> F<S> {
    /// The same value in every lane.
    #[inline(always)]
    pub fn splat(s: S, x: f64) -> Self {
        Self {
            s,
            v: s.splat_f64s(x),
        }
    }
    /// The constant `x` in every lane (with this value's token).
    #[inline(always)]
    pub fn c(self, x: f64) -> Self {
        Self::splat(self.s, x)
    }
    /// The token.
    #[inline(always)]
    pub fn simd(self) -> S {
        self.s
    }
    /// Load `S::F64_LANES` values from the front of `x` (which must be at least that long).
    #[inline(always)]
    pub fn load(s: S, x: &[f64]) -> Self {
        let (head, _) = S::as_simd_f64s(x);
        Self { s, v: head[0] }
    }
    /// Store the lanes at the front of `out` (at least `S::F64_LANES` long).
    #[inline(always)]
    pub fn store(self, out: &mut [f64]) {
        let (head, _) = S::as_mut_simd_f64s(out);
        head[0] = self.v;
    }
    /// IEEE square root per lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        Self {
            s: self.s,
            v: self.s.sqrt_f64s(self.v),
        }
    }
    /// |x| per lane (clears the sign bit, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> Self {
        Self {
            s: self.s,
            v: self.s.abs_f64s(self.v),
        }
    }
    /// `self < o` per lane.
    #[inline(always)]
    pub fn lt(self, o: Self) -> M<S> {
        M {
            s: self.s,
            m: self.s.less_than_f64s(self.v, o.v),
        }
    }
    /// `self <= o` per lane.
    #[inline(always)]
    pub fn le(self, o: Self) -> M<S> {
        M {
            s: self.s,
            m: self.s.less_than_or_equal_f64s(self.v, o.v),
        }
    }
    /// `self > o` per lane.
    #[inline(always)]
    pub fn gt(self, o: Self) -> M<S> {
        M {
            s: self.s,
            m: self.s.greater_than_f64s(self.v, o.v),
        }
    }
    /// `self >= o` per lane.
    #[inline(always)]
    pub fn ge(self, o: Self) -> M<S> {
        M {
            s: self.s,
            m: self.s.greater_than_or_equal_f64s(self.v, o.v),
        }
    }
    /// `self == o` per lane.
    #[inline(always)]
    pub fn eq(self, o: Self) -> M<S> {
        M {
            s: self.s,
            m: self.s.equal_f64s(self.v, o.v),
        }
    }
    /// `f64::max(self, 0.0)` for the values the laws see (see the module notes).
    #[inline(always)]
    pub fn max0(self) -> Self {
        let z = Self::splat(self.s, 0.0);
        self.gt(z).select(self, z)
    }
}

impl<S: Simd> M<S> {
    /// Per lane: `a` where true, `b` where false (exactly one of the two, as a branch).
    #[inline(always)]
    pub fn select(self, a: F<S>, b: F<S>) -> F<S> {
        F {
            s: self.s,
            v: self.s.select_f64s(self.m, a.v, b.v),
        }
    }
    /// Per lane: `a` where true, `b` where false, for 3-vectors.
    #[inline(always)]
    pub fn select3(self, a: V<S>, b: V<S>) -> V<S> {
        V {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }
    /// Both.
    #[inline(always)]
    pub fn and(self, o: Self) -> Self {
        Self {
            s: self.s,
            m: self.s.and_m64s(self.m, o.m),
        }
    }
    /// Either.
    #[inline(always)]
    pub fn or(self, o: Self) -> Self {
        Self {
            s: self.s,
            m: self.s.or_m64s(self.m, o.m),
        }
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:ident) => {
        impl<S: Simd> $tr for F<S> {
            type Output = F<S>;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                F {
                    s: self.s,
                    v: self.s.$op(self.v, o.v),
                }
            }
        }
    };
}
binop!(Add, add, add_f64s);
binop!(Sub, sub, sub_f64s);
binop!(Mul, mul, mul_f64s);
binop!(Div, div, div_f64s);

impl<S: Simd> Neg for F<S> {
    type Output = F<S>;
    #[inline(always)]
    fn neg(self) -> Self {
        F {
            s: self.s,
            v: self.s.neg_f64s(self.v),
        }
    }
}

/// A 3-vector per lane, with nalgebra's operation order.
#[derive(Clone, Copy, Debug)]
pub struct V<S: Simd> {
    /// x.
    pub x: F<S>,
    /// y.
    pub y: F<S>,
    /// z.
    pub z: F<S>,
}

impl<S: Simd> V<S> {
    /// From components.
    #[inline(always)]
    pub fn new(x: F<S>, y: F<S>, z: F<S>) -> Self {
        Self { x, y, z }
    }
    /// Zeros in every lane.
    #[inline(always)]
    pub fn zeros(s: S) -> Self {
        let z = F::splat(s, 0.0);
        Self { x: z, y: z, z }
    }
    /// (x·o.x + y·o.y) + z·o.z, as nalgebra's `dot`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> F<S> {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// |v|² as nalgebra's `norm_squared` (its leading `0 +` is exact for a sum of squares).
    #[inline(always)]
    pub fn norm2(self) -> F<S> {
        self.dot(self)
    }
    /// The cross product, as nalgebra's.
    #[inline(always)]
    pub fn cross(self, b: Self) -> Self {
        Self {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }
    /// Each component times `k`.
    #[inline(always)]
    pub fn scale(self, k: F<S>) -> Self {
        Self {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
}

impl<S: Simd> Add for V<S> {
    type Output = V<S>;
    /// Component-wise sum.
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<S: Simd> Sub for V<S> {
    type Output = V<S>;
    /// Component-wise difference.
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<S: Simd> Neg for V<S> {
    type Output = V<S>;
    /// Component-wise negation.
    #[inline(always)]
    fn neg(self) -> Self {
        V::new(-self.x, -self.y, -self.z)
    }
}

impl<S: Simd> Div<F<S>> for V<S> {
    type Output = V<S>;
    /// Each component over `k`.
    #[inline(always)]
    fn div(self, k: F<S>) -> Self {
        V::new(self.x / k, self.y / k, self.z / k)
    }
}

/// [`crate::contact::rotate_onto_plane`] per lane: the spring projected onto the plane normal
/// to `n`, its length kept; unchanged where it is zero, projected only where the projection is
/// zero.
#[inline(always)]
pub fn rotate_onto_plane<S: Simd>(xi: V<S>, n: V<S>) -> V<S> {
    let s = xi.x.s;
    let zero = F::splat(s, 0.0);
    let len2 = xi.norm2();
    let p = xi - n.scale(xi.dot(n));
    let new2 = p.norm2();
    let scaled = p.scale((len2 / new2).sqrt());
    let rotated = new2.gt(zero).select3(scaled, p);
    len2.eq(zero).select3(xi, rotated)
}
