//! Links the system OpenBLAS that clarabel's SDP cone needs (BLAS/LAPACK; see README set-up).
fn main() {
    println!("cargo:rustc-link-lib=dylib=openblas");
    println!("cargo:rerun-if-changed=build.rs");
}
