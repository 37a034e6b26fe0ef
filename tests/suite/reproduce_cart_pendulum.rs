//! The cart-pendulum T-S PDC reproduction (`loopsim::papers::cart_pendulum`) on the bundled
//! scenarios: one run of the whole study (about 20 s in release on two cores), shared by the
//! tests below, which check its report and its numbers.

use crate::common;

use std::sync::OnceLock;

use loopsim::papers::cart_pendulum::{self, CartPendulumStudy, Options, CITATION};
use loopsim::papers::Verdict;

fn study() -> &'static CartPendulumStudy {
    static STUDY: OnceLock<CartPendulumStudy> = OnceLock::new();
    STUDY.get_or_init(|| {
        cart_pendulum::run(&Options {
            root: common::repo(),
            ..Options::default()
        })
        .unwrap()
    })
}

/// The report starts with the citation, ends with one verdict line per headline, and names no
/// project-internal source (the internal file names of the source papers and their notes).
#[test]
fn the_report_carries_the_citation_and_one_verdict_per_headline() {
    let report = study().report();
    let text = report.to_markdown();
    assert!(text.starts_with(&format!("Reproduction of: {CITATION}")));
    let lines = common::verdict_lines(&text);
    assert_eq!(lines.len(), report.headlines.len(), "{text}");
    for (line, h) in lines.iter().zip(&report.headlines) {
        assert!(line.starts_with(&format!("- {}: ", h.quantity)), "{line}");
    }
    // Twelve published numbers or claims: balance, four regions, two model checks, Theorem 1,
    // the measured ratio, unit variance, the own γ, the ILMI's iteration count.
    assert_eq!(report.headlines.len(), 12);
    common::assert_no_internal_labels(&[&text, &report.table.to_csv(), &report.to_json()]);
}

/// The finite-tilt statement with the measured tilts. Brackets: the region scans bisect to
/// 2e-3 rad; measured 0.8109 rad on the Euler model (deterministic f64 arithmetic: ±5e-3), and
/// 0.8547 rad on both sampled plants (as tests/suite/ts_pdc.rs; ±0.015 for rapier's f32 and the
/// bisection's grid). The paper claims global stability: every one of them has a first failure.
#[test]
fn the_printed_gains_converge_only_up_to_a_finite_tilt() {
    let s = study();
    assert!((0.806..0.816).contains(&s.euler.largest), "{:?}", s.euler);
    assert!((0.84..0.87).contains(&s.physics.largest), "{:?}", s.physics);
    assert!(
        (0.84..0.87).contains(&s.analytic.largest),
        "{:?}",
        s.analytic
    );
    for r in [s.euler, s.euler_bounded, s.physics, s.analytic] {
        let f = r.first_failure.expect("a boundary");
        assert!(f > r.largest && f - r.largest <= 2e-3 + 1e-12, "{r:?}");
    }
    // The 100 N bound does not move the Euler model's region (measured: the same bisection).
    assert!((s.euler_bounded.largest - s.euler.largest).abs() < 2e-3);
    let text = s.finite_tilt_statement();
    assert!(
        text.contains("converge only up to a finite initial tilt")
            && text.contains(&format!("{:.3} rad", s.euler.largest))
            && text.contains(&format!("{:.3} rad", s.physics.largest))
            && text.contains(&format!("{:.3} rad", s.analytic.largest)),
        "{text}"
    );
    let h = &s.report().headlines;
    let euler = h
        .iter()
        .find(|h| h.quantity.ends_with("Euler model (1)"))
        .unwrap();
    assert!(
        matches!(euler.verdict, Verdict::NotReproduced { .. }),
        "{euler}"
    );
}

/// A scan without a boundary reports "≥ max", never the boundary: on the printed rule model
/// (outer rules with the upright B) no tilt up to 1.6 rad fails; with the Euler map's B in those
/// rules one does (measured 1.4375 rad).
#[test]
fn a_scan_without_a_boundary_says_at_least_max() {
    let s = study();
    assert_eq!(s.printed_rules.first_failure, None);
    let h = s
        .report()
        .headlines
        .into_iter()
        .find(|h| h.quantity.ends_with("printed T-S rule model (18)"))
        .unwrap();
    assert_eq!(h.sandbox, "≥ 1.600 rad");
    assert!(s.printed_rules_jacobian_b.first_failure.is_some());
    assert!((1.40..1.48).contains(&s.printed_rules_jacobian_b.largest));
}

/// The paper's γ against the sandbox. Theorem 1 on the printed model does not certify the printed
/// gains (least slack measured +6.276e-3); the committed ILMI gains are certified for the γ their
/// file states (1e-3: the P-step's least γ varies by < 1e-5 across OpenBLAS kernels, unlike the
/// descent's 8.43–8.77), and their closed loop measures Σ xᵀx / Σ v² below γ² (measured 10.7 vs
/// 71.9). The printed gains' ratio with the printed S is below 0.32 (measured 0.0273).
#[test]
fn the_papers_gamma_beside_what_the_sandbox_certifies_and_measures() {
    let s = study();
    let t = s.paper_slack.expect("the printed gains are not certified");
    assert!(t > 1e-3 && t < 2e-2, "{t}");
    let stated = s.ilmi_gamma_stated.unwrap();
    assert!(
        (s.ilmi_gamma - stated).abs() < 1e-3 * stated,
        "{} vs {stated}",
        s.ilmi_gamma
    );
    let g2 = s.ilmi_gamma * s.ilmi_gamma;
    assert!(s.ilmi_ratio_identity < g2 && s.ilmi_ratio_identity > 5.0);
    assert!(
        s.paper_ratio_s > 0.01 && s.paper_ratio_s < 0.05,
        "{}",
        s.paper_ratio_s
    );
    // At unit variance the pole falls with the force at its bound (measured |θ(60 s)| = 7.1 rad).
    assert!(
        s.unit_variance.0 > 1.0 && s.unit_variance.1 >= 99.9,
        "{:?}",
        s.unit_variance
    );
    let kinds: Vec<&str> = s
        .report()
        .headlines
        .iter()
        .map(|h| match h.verdict {
            Verdict::Reproduced { .. } => "r",
            Verdict::NotReproduced { .. } => "n",
            Verdict::NotComparable { .. } => "c",
        })
        .collect();
    assert_eq!(kinds.join(""), "rnrnnrnnrncc");
}

/// The CSV: a header and five fields per row (no label with a comma), regions with their first
/// failure (empty when none).
#[test]
fn the_csv_has_one_row_per_measure() {
    let csv = study().report().table.to_csv();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("quantity,gains,model,value,unit"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == 5), "{csv}");
    // 10 regions × 2 rows + 9 single measures.
    assert_eq!(rows.len(), 29, "{csv}");
    let none = rows
        .iter()
        .find(|r| r[0] == "region_first_failure" && r[2] == "printed_rules")
        .unwrap();
    assert_eq!(none[3], "");
}
