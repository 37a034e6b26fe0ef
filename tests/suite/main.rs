//! The integration tests, as one test binary: each file of this folder is a module (as each was
//! its own binary before). One binary links the whole tree once instead of once per file, which
//! was most of a clean build's time after the dependencies (measured in docs/testing.md), and
//! lets the test harness spread every test over the cores.
//!
//! Run one file's tests with a filter: `cargo test --release --test suite -- lmi::`.
//! Kept as binaries of their own (tests/*.rs): `alloc` (a counting global allocator), `memory`
//! (the process's peak memory), `live` (a real-time run against a viewer, which other tests'
//! load would slow) and `snapshots` (insta names its files by the binary's module path).

#[path = "../common/mod.rs"]
mod common;

mod airplane;
mod arm_control;
mod bad_scenario;
mod bad_urdf;
mod cli;
mod dob;
mod docs_links;
mod estimation;
mod expectations;
mod floating_base;
mod frequency_response;
mod fuzz_mesh;
mod fuzz_scenario;
mod fuzz_urdf;
mod gains_files;
mod ilmi;
mod json_output;
mod layering;
mod link_inertia;
mod literature;
mod lmi;
mod lqr;
mod meshes;
mod model;
mod motor;
mod multicopter;
mod physics_vs_model;
mod published_robots;
mod recordings;
mod report;
mod reproduce_cart_pendulum;
mod reproduce_dob;
mod riccati;
mod rigid;
mod rolling;
mod sdp_link;
mod self_collision;
mod sweep;
mod sweep_table;
mod synth;
mod three_rrr;
mod ts_pdc;
mod two_wheel;
mod urdf_robots;
