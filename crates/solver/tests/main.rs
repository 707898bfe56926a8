//! Validation tests of polydem-solver (one test binary; the modules live in `validation/`).

mod validation;
