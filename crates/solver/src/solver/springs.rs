//! The springs of the listed pairs (tangential and rolling, one per pair of the neighbour
//! list, in its order) and their touch flags: which are kept, the carry into a new list by
//! global ids, the flags a new list starts with. The pair pass updates them
//! ([`super::pairs`]); particles changing ranks take theirs along ([`super::migrate`]).

use polydem_core::Vec3;

use crate::neighbor::{self, Listed};

/// Per listed pair: springs and touch flags.
#[derive(Debug, Clone, Default)]
pub(super) struct PairSprings {
    /// Tangential springs per listed pair (empty without tangential history).
    pub(super) xi: Vec<Vec3>,
    /// Rolling springs per listed pair (empty without EPSD).
    pub(super) roll: Vec<Vec3>,
    /// 1 where the pair touched at the last force evaluation (its springs may be set and its
    /// partner share is not zero), else 0.
    pub(super) touch: Vec<u8>,
    /// Whether tangential springs are kept.
    tangential: bool,
    /// Whether rolling springs are kept.
    rolling: bool,
    /// Whether the touch flags are a state of their own (JKR's formed flag: a contact in
    /// tension has no spring to mark it), carried into a new list by ids.
    bonds: bool,
    /// The touch flags carried into the new list (with `bonds`), for
    /// [`PairSprings::mark_carried`].
    carried_touch: Vec<u8>,
}

impl PairSprings {
    /// No pair yet; keeping tangential and/or rolling springs, and with `bonds` the touch
    /// flags across rebuilds.
    pub(super) fn new(tangential: bool, rolling: bool, bonds: bool) -> Self {
        Self {
            tangential,
            rolling,
            bonds,
            ..Self::default()
        }
    }

    /// Pair `p`'s tangential and rolling springs (zeros where not kept).
    #[inline]
    pub(super) fn at(&self, p: usize) -> (Vec3, Vec3) {
        (
            self.xi.get(p).copied().unwrap_or_default(),
            self.roll.get(p).copied().unwrap_or_default(),
        )
    }

    /// Set pair `p`'s springs (those kept).
    pub(super) fn set(&mut self, p: usize, xi: Vec3, roll: Vec3) {
        if let Some(v) = self.xi.get_mut(p) {
            *v = xi;
        }
        if let Some(v) = self.roll.get_mut(p) {
            *v = roll;
        }
    }

    /// The springs of list `old` carried into list `new` of `pairs` pairs (by global ids,
    /// through `new_of_old`: each old owned index's new one); new pairs start at zero. The
    /// touch flags are left for [`PairSprings::mark_carried`].
    pub(super) fn carry(
        &mut self,
        old: Listed<'_>,
        new: Listed<'_>,
        new_of_old: &[u32],
        pairs: usize,
    ) {
        let carry = |v: &[Vec3]| neighbor::carry_history(old, v, new, new_of_old);
        if self.tangential {
            self.xi = carry(&self.xi);
            self.xi.resize(pairs, Vec3::zeros());
        }
        if self.rolling {
            self.roll = carry(&self.roll);
            self.roll.resize(pairs, Vec3::zeros());
        }
        if self.bonds {
            self.carried_touch = neighbor::carry_history(old, &self.touch, new, new_of_old);
            self.carried_touch.resize(pairs, 0);
        }
    }

    /// Touch flags for `pairs` pairs from the springs: set where a spring is (the pair pass
    /// reads a spring only where the pair touched last step).
    pub(super) fn mark_carried(&mut self, pairs: usize) {
        self.touch.clear();
        self.touch.resize(pairs, 0);
        let set = |v: Option<&Vec3>| v.is_some_and(|v| *v != Vec3::zeros());
        for (k, t) in self.touch.iter_mut().enumerate() {
            *t = u8::from(set(self.xi.get(k)) || set(self.roll.get(k)));
        }
        if self.bonds {
            for (t, c) in self.touch.iter_mut().zip(&self.carried_touch) {
                *t |= *c;
            }
            self.carried_touch.clear();
        }
    }

    /// Zero springs (those kept) and no touch for a new list of `pairs` pairs.
    pub(super) fn reset(&mut self, pairs: usize) {
        self.xi.clear();
        self.roll.clear();
        if self.tangential {
            self.xi.resize(pairs, Vec3::zeros());
        }
        if self.rolling {
            self.roll.resize(pairs, Vec3::zeros());
        }
        self.touch.clear();
        self.touch.resize(pairs, 0);
    }
}
