//! The one place that maps contact keywords to types.
//!
//! Adding a model: one new file in `contact/`, one `mod` line in `contact/mod.rs`, one arm in
//! [`ContactSpec::from_keywords`] and, for a normal or tangential part, one arm in
//! [`ContactSpec::dispatch`]. Keywords follow LAMMPS names where one exists. A
//! [`crate::ContactConfig`] carries the typed [`ContactSpec`]: a scene reads its keywords into
//! its schema's closed enums and resolves them into one at validation (polydem-scene's
//! `validate.rs`, one arm there too), so nothing parses a keyword twice.
//!
//! | part | keywords |
//! |---|---|
//! | normal | `hooke`, `hertz` |
//! | damping | `restitution` (per actual pair mass), `mfix` (nominal phase masses, `hooke`), `tsuji` (`hertz`) |
//! | tangential | `none`, `linear_history`, `mindlin` |
//! | rolling | `none`, `constant`, `epsd` |
//! | cohesion | `none`, `vdw`, `sjkr`, `sjkr2`, `dmt` (`hertz`), `jkr` (`hertz`) |

use super::{
    CohesionModel, Hertz, Hooke, LinearHistory, Mindlin, NoFriction, NormalModel, RollingModel,
    TangentialModel,
};
use crate::error::{SolverError, config_err};

/// Normal part chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalKind {
    /// Linear spring–dashpot with per-pair-mass damping.
    Hooke,
    /// Linear spring–dashpot with MFiX's nominal-mass damping.
    HookeMfix,
    /// Hertz with Tsuji damping mapped from e.
    Hertz,
}

/// Tangential part chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentialKind {
    /// None.
    None,
    /// Constant k_t with history.
    LinearHistory,
    /// Mindlin k_t with history.
    Mindlin,
}

/// A resolved choice of contact parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactSpec {
    /// Normal and damping.
    pub normal: NormalKind,
    /// Tangential.
    pub tangential: TangentialKind,
    /// Rolling.
    pub rolling: RollingModel,
    /// Cohesion.
    pub cohesion: CohesionModel,
}

/// Something generic over the law's types, called by [`ContactSpec::dispatch`].
pub trait LawVisitor {
    /// The result.
    type Output;
    /// Called with the concrete parts.
    fn visit<N: NormalModel, T: TangentialModel>(self, normal: N, tangential: T) -> Self::Output;
}

impl ContactSpec {
    /// Resolve keywords.
    ///
    /// # Errors
    /// [`SolverError::Config`] naming the key of an unknown keyword or an impossible
    /// combination.
    pub fn from_keywords(
        normal: &str,
        damping: &str,
        tangential: &str,
        rolling: &str,
    ) -> Result<Self, SolverError> {
        let normal = match (normal, damping) {
            ("hooke", "restitution") => NormalKind::Hooke,
            ("hooke", "mfix") => NormalKind::HookeMfix,
            ("hertz", "tsuji" | "restitution") => NormalKind::Hertz,
            ("hooke" | "hertz", d) => {
                return Err(config_err(
                    "contact.damping",
                    format!(
                        "`{d}` is not a damping for `{normal}` (hooke: restitution, mfix; hertz: tsuji)"
                    ),
                ));
            }
            (n, _) => {
                return Err(config_err(
                    "contact.normal",
                    format!("unknown normal model `{n}` (hooke, hertz)"),
                ));
            }
        };
        let tangential = match tangential {
            "none" => TangentialKind::None,
            "linear_history" => TangentialKind::LinearHistory,
            "mindlin" => TangentialKind::Mindlin,
            t => {
                return Err(config_err(
                    "contact.tangential",
                    format!("unknown tangential model `{t}` (none, linear_history, mindlin)"),
                ));
            }
        };
        check_tangential(normal, tangential)?;
        let rolling = match rolling {
            "none" => RollingModel::None,
            "constant" => RollingModel::ConstantTorque,
            "epsd" => RollingModel::Epsd,
            r => {
                return Err(config_err(
                    "contact.rolling",
                    format!("unknown rolling model `{r}` (none, constant, epsd)"),
                ));
            }
        };
        Ok(Self {
            normal,
            tangential,
            rolling,
            cohesion: CohesionModel::None,
        })
    }

    /// This choice with the cohesion of keyword `cohesion`.
    ///
    /// # Errors
    /// [`SolverError::Config`] naming `contact.cohesion` for an unknown keyword or a law that
    /// needs `hertz` under another normal model.
    pub fn with_cohesion(mut self, cohesion: &str) -> Result<Self, SolverError> {
        self.cohesion = match cohesion {
            "none" => CohesionModel::None,
            "vdw" => CohesionModel::Vdw,
            "sjkr" => CohesionModel::Sjkr,
            "sjkr2" => CohesionModel::Sjkr2,
            "dmt" => CohesionModel::Dmt,
            "jkr" => CohesionModel::Jkr,
            c => {
                return Err(config_err(
                    "contact.cohesion",
                    format!("unknown cohesion model `{c}` (none, vdw, sjkr, sjkr2, dmt, jkr)"),
                ));
            }
        };
        self.check()?;
        Ok(self)
    }

    /// The cohesion's keyword.
    pub fn cohesion_name(&self) -> &'static str {
        match self.cohesion {
            CohesionModel::None => "none",
            CohesionModel::Vdw => "vdw",
            CohesionModel::Sjkr => "sjkr",
            CohesionModel::Sjkr2 => "sjkr2",
            CohesionModel::Dmt => "dmt",
            CohesionModel::Jkr => "jkr",
        }
    }

    /// Check a choice made by type: the combinations keywords cannot express are refused in
    /// [`ContactSpec::from_keywords`] already (a damping belongs to its normal part in
    /// [`NormalKind`]); `mindlin` needs `hertz`, and so do the `dmt` and `jkr` cohesions.
    ///
    /// # Errors
    /// [`SolverError::Config`] naming `contact.tangential` or `contact.cohesion`.
    pub fn check(&self) -> Result<(), SolverError> {
        check_tangential(self.normal, self.tangential)?;
        if self.cohesion.needs_hertz() && self.normal != NormalKind::Hertz {
            return Err(config_err(
                "contact.cohesion",
                format!(
                    "`{}` needs the `hertz` normal model (its E*), as LAMMPS' adhesive models",
                    self.cohesion_name()
                ),
            ));
        }
        Ok(())
    }

    /// Call `v` with the concrete types of this choice (static dispatch inside).
    pub fn dispatch<V: LawVisitor>(&self, v: V) -> V::Output {
        match (self.normal, self.tangential) {
            (NormalKind::Hooke, TangentialKind::None) => v.visit(Hooke { mfix: false }, NoFriction),
            (NormalKind::Hooke, _) => v.visit(Hooke { mfix: false }, LinearHistory),
            (NormalKind::HookeMfix, TangentialKind::None) => {
                v.visit(Hooke { mfix: true }, NoFriction)
            }
            (NormalKind::HookeMfix, _) => v.visit(Hooke { mfix: true }, LinearHistory),
            (NormalKind::Hertz, TangentialKind::None) => v.visit(Hertz, NoFriction),
            (NormalKind::Hertz, TangentialKind::LinearHistory) => v.visit(Hertz, LinearHistory),
            (NormalKind::Hertz, TangentialKind::Mindlin) => v.visit(Hertz, Mindlin),
        }
    }

    /// Keyword names of this choice, `normal/damping + tangential + rolling`.
    pub fn names(&self) -> (&'static str, &'static str, &'static str, &'static str) {
        let (n, d) = match self.normal {
            NormalKind::Hooke => ("hooke", "restitution"),
            NormalKind::HookeMfix => ("hooke", "mfix"),
            NormalKind::Hertz => ("hertz", "tsuji"),
        };
        let t = match self.tangential {
            TangentialKind::None => "none",
            TangentialKind::LinearHistory => "linear_history",
            TangentialKind::Mindlin => "mindlin",
        };
        let r = match self.rolling {
            RollingModel::None => "none",
            RollingModel::ConstantTorque => "constant",
            RollingModel::Epsd => "epsd",
        };
        (n, d, t, r)
    }
}

fn check_tangential(normal: NormalKind, tangential: TangentialKind) -> Result<(), SolverError> {
    if tangential == TangentialKind::Mindlin && normal != NormalKind::Hertz {
        return Err(config_err(
            "contact.tangential",
            "`mindlin` needs the `hertz` normal model",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_resolve_and_bad_ones_name_their_key() {
        let s = ContactSpec::from_keywords("hertz", "tsuji", "mindlin", "epsd").unwrap();
        assert_eq!(s.names(), ("hertz", "tsuji", "mindlin", "epsd"));
        let e = ContactSpec::from_keywords("hook", "restitution", "none", "none").unwrap_err();
        assert!(e.to_string().contains("contact.normal"), "{e}");
        let e = ContactSpec::from_keywords("hooke", "restitution", "mindlin", "none").unwrap_err();
        assert!(e.to_string().contains("contact.tangential"), "{e}");
        let e = ContactSpec::from_keywords("hertz", "mfix", "none", "none").unwrap_err();
        assert!(e.to_string().contains("contact.damping"), "{e}");
        let h = ContactSpec::from_keywords("hooke", "restitution", "none", "none").unwrap();
        assert_eq!(h.with_cohesion("vdw").unwrap().cohesion_name(), "vdw");
        let e = h.with_cohesion("jkr").unwrap_err();
        assert!(e.to_string().contains("contact.cohesion"), "{e}");
        let e = h.with_cohesion("glue").unwrap_err();
        assert!(e.to_string().contains("contact.cohesion"), "{e}");
    }
}
