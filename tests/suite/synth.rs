//! `loopsim synth`: design specs solved, reported and saved; the saved gains driving a scenario;
//! bad specs rejected with the key that is wrong.

use crate::common;

use std::process::Command;

use loopsim::control::lqr::{Lqr, LqrDesign};
use loopsim::design::Spec;
use loopsim::gains::read_gains;
use loopsim::scenario::Scenario;
use loopsim::synth::regions::Region;
use nalgebra::{DMatrix, DVector};

fn spec(name: &str) -> Spec {
    Spec::load(&common::repo().join("scenarios/designs").join(name)).unwrap()
}

/// The spec's LQR on the scenario's model equals the scenario's own LQR design.
#[test]
fn spec_lqr_equals_the_scenario_lqr() {
    let report = spec("cart_pendulum_lqr.toml").solve().unwrap();
    let scenario =
        Scenario::load(&common::repo().join("scenarios/cart_pendulum_lqr.toml")).unwrap();
    let setup = scenario.build().unwrap();
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    let lqr = Lqr::design(
        setup.model.as_ref(),
        DVector::zeros(4),
        DVector::zeros(1),
        &q,
        &DMatrix::identity(1, 1),
        LqrDesign::Continuous,
        1e-3,
    )
    .unwrap();
    assert!((&report.gains[0] - &lqr.k).amax() < 1e-12);
    // Both sides above go through the same Riccati solver; the gain is also checked against an
    // independent one: Kleinman's Newton iteration, each step a Lyapunov equation solved here by
    // its Kronecker form with LU, from a stabilising start (the gain scaled by 1.5: only the
    // start, Newton converges to the unique stabilising solution from any stabilising gain).
    let (a, b) = (&lqr.a, &lqr.b);
    let n = a.nrows();
    let mut k = &lqr.k * 1.5;
    for _ in 0..30 {
        let ac = a - b * &k;
        let rhs = -(&q + k.transpose() * &k);
        let kron = DMatrix::from_fn(n * n, n * n, |r, c| {
            let (i, j, p, l) = (r % n, r / n, c % n, c / n);
            let left = if j == l { ac[(p, i)] } else { 0.0 };
            let right = if i == p { ac[(l, j)] } else { 0.0 };
            left + right
        });
        let x = kron
            .lu()
            .solve(&DVector::from_column_slice(rhs.as_slice()))
            .unwrap();
        let x = DMatrix::from_column_slice(n, n, x.as_slice());
        k = b.transpose() * x;
    }
    let rel = (&k - &report.gains[0]).amax() / k.amax();
    assert!(rel < 1e-9, "Kleinman {k} vs {}: {rel:e}", report.gains[0]);
}

/// The committed gains file is what the spec produces today (to 1e-3 relative: the answer follows
/// the BLAS kernel's rounding, measured 1.2e-4 apart between Sandybridge and SkylakeX, 5e-8
/// between the others of SkylakeX, Haswell, Zen, Nehalem), its poles lie in every region for all
/// three linearisations, and the scenario that applies it balances both plants.
#[test]
fn region_gains_are_current_and_balance_both_plants() {
    let s = spec("cart_pendulum_region.toml");
    let report = s.solve().unwrap();
    let (_, committed) = read_gains(&s.gains_path().unwrap()).unwrap();
    assert_eq!(committed.len(), 1, "one common gain");
    let rel = (&committed[0] - &report.gains[0]).amax() / report.gains[0].amax();
    assert!(
        rel < 1e-3,
        "stale gains file: {} vs {}",
        committed[0],
        report.gains[0]
    );
    let regions = [
        Region::HalfPlane { max_real: -2.0 },
        Region::Sector {
            half_angle_rad: 45f64.to_radians(),
        },
        Region::Disk {
            center: 0.0,
            radius: 15.0,
        },
    ];
    assert_eq!(report.poles.len(), 3);
    for poles in &report.poles {
        for &(re, im) in poles {
            assert!(
                regions.iter().all(|r| r.contains(re, im)),
                "pole {re}{im:+}i outside a region"
            );
        }
    }
    // The same promise recomputed here for the committed K, not taken from the report: the
    // poles of A − B K at the three operating points from the scenario model's own
    // linearisation (the spec's points θ = 0, ±0.3 rad).
    for (theta, a, b) in operating_points() {
        for p in (&a - &b * &committed[0]).complex_eigenvalues().iter() {
            // The regions' strict margins hold by 1e-6 at least (the LMI certificate), and the
            // committed K is within 1e-3 of today's: 1e-4 of slack on the boundaries.
            let inside = regions.iter().all(|r| match r {
                Region::HalfPlane { max_real } => p.re < max_real + 1e-4,
                Region::Sector { half_angle_rad } => {
                    p.im.abs() <= -p.re * half_angle_rad.tan() * (1.0 + 1e-4)
                }
                Region::Disk { center, radius } => (p.re - center).hypot(p.im) < radius + 1e-4,
                _ => r.contains(p.re, p.im),
            });
            assert!(
                inside,
                "θ = {theta}: pole {p} of the committed K outside a region"
            );
        }
    }
    let run = common::run_quiet(
        &Scenario::load(&common::repo().join("scenarios/cart_pendulum_state_feedback.toml"))
            .unwrap(),
    );
    for t in common::both_plants(&run) {
        // The slowest pole is at Re s ≈ −2.1: after 5 s the state is at e⁻¹⁰ of its start (measured |θ| 2.5e-5).
        let fin = t.final_state();
        assert!(
            fin[2].abs() < 1e-3 && fin[0].abs() < 1e-2,
            "{:?}: final {fin:?}",
            t.plant
        );
    }
}

/// The three-rule discrete PDC H∞ design is certified and each rule's own loop is Schur stable;
/// the bound is within 1 % of the optimum (the default back-off).
#[test]
fn pdc_hinf_design_is_certified() {
    let report = spec("cart_pendulum_pdc_hinf.toml").solve().unwrap();
    assert_eq!(report.gains.len(), 3);
    for poles in &report.poles {
        assert!(poles.iter().all(|(re, im)| re.hypot(*im) < 1.0));
    }
    let f = report.feedback.as_ref().unwrap();
    let (g, opt) = (f.gamma.unwrap(), f.gamma_optimal.unwrap());
    assert!(
        g >= opt * (1.0 - 1e-6) && g <= opt * 1.01,
        "γ {g}, optimum {opt}"
    );
    assert!(report.certificate.contains("strict ones hold"));
    // The committed gains file that scenarios/cart_pendulum_pdc_own.toml applies is current.
    let (_, committed) =
        read_gains(&spec("cart_pendulum_pdc_hinf.toml").gains_path().unwrap()).unwrap();
    // 1e-4: SkylakeX, Haswell, Sandybridge and Nehalem kernels agree to 1.5e-5 on these gains.
    assert_eq!(committed.len(), report.gains.len(), "one gain per rule");
    for (c, k) in committed.iter().zip(&report.gains) {
        assert!(
            (c - k).amax() / k.amax() < 1e-4,
            "stale PDC gains: {c} vs {k}"
        );
    }
}

/// The CLI prints gains, poles, γ and the certificate, and writes a gains file a scenario reads.
#[test]
fn cli_writes_a_gains_file_a_scenario_can_use() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args([
            "synth",
            "scenarios/designs/cart_pendulum_region.toml",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(common::repo())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("K (u = −K x)")
            && stdout.contains("poles model 3")
            && stdout.contains("certificate"),
        "{stdout}"
    );
    let (file, k) = read_gains(&out).unwrap();
    assert_eq!(file.convention, "u = -K x");
    assert_eq!(k[0].shape(), (1, 4));
    // What the file's K promises, recomputed here from the scenario's model: at each of the
    // spec's three operating points, the poles of A − B K (the model's own linearisation,
    // u = 0) in Re s < −2, inside the 45° sector and in |s| < 15. A zero, sign-flipped or
    // mis-ordered K leaves the upright pole unstable.
    for (theta, a, b) in operating_points() {
        let poles = (&a - &b * &k[0]).complex_eigenvalues();
        for p in poles.iter() {
            // The LMI's strict margins hold by 1e-6 at least (its certificate); 1e-9 here.
            assert!(p.re < -2.0 + 1e-9, "θ = {theta}: pole {p} right of −2");
            assert!(
                p.im.abs() <= -p.re * (1.0 + 1e-9),
                "θ = {theta}: pole {p} outside 45°"
            );
            assert!(p.norm() < 15.0, "θ = {theta}: pole {p} outside |s| < 15");
        }
    }
}

/// The cart-pendulum model's own linearisation (u = 0) at the region spec's three operating
/// points θ = 0, ±0.3 rad: (θ, A, B).
fn operating_points() -> Vec<(f64, DMatrix<f64>, DMatrix<f64>)> {
    let model = Scenario::load(&common::repo().join("scenarios/cart_pendulum_lqr.toml"))
        .unwrap()
        .build()
        .unwrap()
        .model;
    [0.0, 0.3, -0.3]
        .into_iter()
        .map(|theta| {
            let x = DVector::from_vec(vec![0.0, 0.0, theta, 0.0]);
            let (a, b) = loopsim::models::linearize(model.as_ref(), &x, &DVector::zeros(1));
            (theta, a, b)
        })
        .collect()
}

fn rejected(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["synth", path.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("help:") && !stderr.contains("panicked"),
        "{stderr}"
    );
    stderr
}

#[test]
fn bad_specs_name_the_wrong_key() {
    let head = "[system]\ntime = \"continuous\"\n[[system.models]]\n";
    let design = "[design]\nmethod = \"lqr\"\nq_diag = [1.0, 1.0]\nr_diag = [1.0]\n";
    let e = rejected(&format!(
        "{head}a = [[0.0, 1.0, 2.0], [0.0, 0.0, 1.0]]\nb2 = [[0.0], [1.0]]\n{design}"
    ));
    assert!(
        e.contains("bad.toml:4:") && e.contains("system.models.0.a") && e.contains("square"),
        "{e}"
    );
    let e = rejected(&format!(
        "{head}a = [[0.0, 1.0], [0.0, 0.0]]\nb2 = [[0.0], [1.0], [2.0]]\n{design}"
    ));
    assert!(e.contains("bad.toml:5:") && e.contains("b2"), "{e}");
    let e = rejected(&format!(
        "{head}a = [[0.0, 1.0], [0.0]]\nb2 = [[0.0], [1.0]]\n{design}"
    ));
    assert!(
        e.contains("bad.toml:4:") && e.contains("rows of different lengths"),
        "{e}"
    );
    let e = rejected(&format!("{head}a = [[0.0, 1.0], [0.0, 0.0]]\nb2 = [[0.0], [1.0]]\n[design]\nmethod = \"lqr\"\nq_diag = [1.0]\nr_diag = [1.0]\n"));
    assert!(e.contains("q_diag") && e.contains("bad.toml:8:"), "{e}");
    let e = rejected(&format!(
        "{head}a = [[0.0, 1.0], [0.0, 0.0]]\nb2 = [[0.0], [1.0]]\n[system.extra]\n"
    ));
    assert!(e.contains("unknown field `extra`"), "{e}");
}

/// An infeasible design (an unstable mode the input cannot reach) is an error, never a gain.
#[test]
fn infeasible_design_is_reported() {
    let e = rejected("[system]\ntime = \"continuous\"\n[[system.models]]\na = [[1.0, 0.0], [0.0, -1.0]]\nb2 = [[0.0], [1.0]]\n[design]\nmethod = \"stabilize\"\n");
    assert!(e.contains("infeasible"), "{e}");
}

/// `loopsim synth` of a design spec with the given environment; returns (stdout, gains file).
fn synth_with(design: &str, env: &[(&str, &str)]) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("k.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["synth", design, "--out", out.to_str().unwrap()])
        .envs(env.iter().copied())
        .current_dir(common::repo())
        .output()
        .unwrap();
    // All but the line that names the (temporary) output file.
    let stdout: String = String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| !l.starts_with("gains written to"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(
        o.status.success(),
        "{design} {env:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (stdout, std::fs::read_to_string(out).unwrap())
}

/// OpenBLAS runs on one thread inside loopsim whatever OPENBLAS_NUM_THREADS says, so the ILMI —
/// the design most sensitive to rounding (its γ-descent follows it) — prints and writes the same
/// bytes with 1 and 2 threads. (Before, 1 and 2 threads gave least γ 7.87 and 7.78.)
#[test]
fn synth_output_is_the_same_with_one_and_two_blas_threads() {
    let design = "scenarios/designs/cart_pendulum_pdc_ilmi.toml";
    let one = synth_with(
        design,
        &[("OPENBLAS_NUM_THREADS", "1"), ("LOOPSIM_CACHE_DIR", "off")],
    );
    let two = synth_with(
        design,
        &[("OPENBLAS_NUM_THREADS", "2"), ("LOOPSIM_CACHE_DIR", "off")],
    );
    assert_eq!(one, two);
}

/// The design cache: a second solve is served from it with the same bytes out; entries that are
/// damaged (cut short, or a point changed to one that fails the LMIs) are never taken on trust —
/// their checksum does not match, so the problem is solved again — and the answer is still
/// certified and the same.
#[test]
fn cached_designs_are_rechecked_and_give_the_same_answer() {
    let cache = tempfile::tempdir().unwrap();
    let env = [("LOOPSIM_CACHE_DIR", cache.path().to_str().unwrap())];
    let design = "scenarios/designs/cart_pendulum_pdc_hinf.toml";
    let fresh = synth_with(design, &[("LOOPSIM_CACHE_DIR", "off")]);
    let first = synth_with(design, &env);
    let entries: Vec<_> = std::fs::read_dir(cache.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(!entries.is_empty(), "nothing was cached");
    assert_eq!(synth_with(design, &env), first);
    assert_eq!(first, fresh);
    for (k, path) in entries.iter().enumerate() {
        let mut bytes = std::fs::read(path).unwrap();
        if k % 2 == 0 {
            bytes.truncate(bytes.len() - 3);
        } else {
            // Keep the header and status, zero the point: X = 0 fails X ≻ 0.
            let n = bytes.len();
            let status_len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            bytes[16 + status_len..n].fill(0);
        }
        std::fs::write(path, bytes).unwrap();
    }
    let again = synth_with(design, &env);
    assert!(again.0.contains("strict ones hold"), "{}", again.0);
    assert_eq!(again, fresh);
}
