//! Integration tests of polydem-geometry (one test binary; modules in this folder).

mod common;
mod mfix_hopper;
mod model;
mod queries;
mod shapes;
mod stl_files;
mod topology;
