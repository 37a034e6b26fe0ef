//! The disturbance-observer PI reproduction (`loopsim::papers::dob`) on the printed airplane data
//! and the bundled scenario: one run of the whole study (about 4 s in release: 2 + 27 Theorem 1
//! designs and six 20 s runs), shared by the tests below.

use crate::common;

use std::sync::OnceLock;

use loopsim::papers::dob::{self, DobStudy, Options, CITATION};
use loopsim::papers::{Reproduction, Verdict};

fn study() -> &'static DobStudy {
    static STUDY: OnceLock<DobStudy> = OnceLock::new();
    STUDY.get_or_init(|| {
        dob::run(&Options {
            root: common::repo(),
            ..Options::default()
        })
        .unwrap()
    })
}

/// The report starts with the citation (with its DOI), ends with one verdict line per headline,
/// and names no project-internal source (the internal file names of the source papers).
#[test]
fn the_report_carries_the_citation_and_one_verdict_per_headline() {
    let report = study().report();
    let text = report.to_markdown();
    assert!(text.starts_with(&format!("Reproduction of: {CITATION}")));
    assert!(text.contains("doi:10.1007/978-3-662-48365-7_17"));
    let lines = common::verdict_lines(&text);
    assert_eq!(lines.len(), report.headlines.len(), "{text}");
    for (line, h) in lines.iter().zip(&report.headlines) {
        assert!(line.starts_with(&format!("- {}: ", h.quantity)), "{line}");
    }
    // Feasibility, gains, mean error, convergence, the estimate's figure.
    let kinds: String = report
        .headlines
        .iter()
        .map(|h| match h.verdict {
            Verdict::Reproduced { .. } => 'r',
            Verdict::NotReproduced { .. } => 'n',
            Verdict::NotComparable { .. } => 'c',
        })
        .collect();
    assert_eq!(kinds, "rcrnc");
    common::assert_no_internal_labels(&[&text, &report.table.to_csv(), &report.to_json()]);
}

/// Theorem 1 on the printed data: feasible with the sandbox's μ = 10, α = β = 1 (every strict
/// LMI re-checked: least margins measured 7.8e-2 and 7.5e-3) and for all 27 scalar choices of
/// the default scan; the bundled scenario runs the same observer gain (checked inside `run`).
#[test]
fn theorem1_is_feasible_on_the_printed_data() {
    let s = study();
    let least = |m: &[loopsim::synth::lmi::LmiMargin]| {
        m.iter()
            .filter(|m| m.strict)
            .map(|m| m.min_eigenvalue)
            .fold(f64::INFINITY, f64::min)
    };
    assert!(least(&s.robust.controller_margins) > 0.0);
    assert!(least(&s.robust.observer_margins) > 0.0);
    assert_eq!(s.robust.k.len(), 3, "one gain per plant rule");
    assert_eq!((s.scan_tried, s.scan_feasible), (27, 27));
}

/// What the run measures (as tests/suite/airplane.rs): y settles within ±0.5 of 5 by 1.30 s, its mean
/// error over the last 10 s is −2.2e-4 (bound 5e-3: the verdict's 1e-3 of y_d) and its peak 0.0114
/// (bounds 0.008–0.02), d̂₁ − d₁ RMS 0.0225 (bound 0.04). The ripple's parts: 0.0126 without d₂,
/// 0.0119 without ΔA, ΔB, 0.0077 without both, 0.0019 at a quarter of the step and period, so
/// the last part scales with the hold (bounds: below 0.01, and at least 2× smaller when finer).
#[test]
fn the_run_tracks_with_a_bounded_ripple_and_its_parts_are_measured() {
    let s = study();
    let r = &s.run;
    assert!(r.settle_s < 2.0, "{r:?}");
    assert!(r.mean_error.abs() < 5e-3, "{r:?}");
    assert!((0.008..0.02).contains(&r.peak_error), "{r:?}");
    assert!(r.estimate_rms < 0.04, "{r:?}");
    assert!(
        s.run_nominal.peak_error > 2.0 * r.peak_error,
        "{:?}",
        s.run_nominal
    );
    assert!(
        s.run_without_both.peak_error < 0.01,
        "{:?}",
        s.run_without_both
    );
    assert!(
        s.run_without_both_fine.peak_error * 2.0 < s.run_without_both.peak_error,
        "{:?}",
        s.run_without_both_fine
    );
    let h = s
        .report()
        .headlines
        .into_iter()
        .find(|h| h.quantity.starts_with("tracking error converges"))
        .unwrap();
    assert_eq!(h.sandbox, format!("{:.4}", r.peak_error));
    assert!(matches!(h.verdict, Verdict::NotReproduced { .. }));
}

/// The CSV: a header and one row of five fields per run.
#[test]
fn the_csv_has_one_row_per_run() {
    let csv = study().report().table.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("run,settle_s,mean_error,peak_error,estimate_rms")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    assert!(rows
        .iter()
        .all(|r| r.len() == 5 && r[1].parse::<f64>().is_ok()));
}

/// The numbers printed in `s` (e.g. "7.8e-2", "-2.20e-4", "0.0114", "10"), each with half a unit
/// of its last printed digit: how far the f64 it was printed from can lie.
fn printed_numbers(s: &str) -> Vec<(f64, f64)> {
    let c: Vec<char> = s.chars().collect();
    let digits_from = |mut j: usize| {
        while j < c.len() && c[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if !c[i].is_ascii_digit() {
            i += 1;
            continue;
        }
        let start = if i > 0 && matches!(c[i - 1], '-' | '+') {
            i - 1
        } else {
            i
        };
        let mut j = digits_from(i);
        let mut decimals = 0;
        if j + 1 < c.len() && c[j] == '.' && c[j + 1].is_ascii_digit() {
            let end = digits_from(j + 1);
            decimals = end - j - 1;
            j = end;
        }
        let mut exponent = 0;
        let signed = j + 2 < c.len() && matches!(c[j + 1], '-' | '+') && c[j + 2].is_ascii_digit();
        if j + 1 < c.len() && c[j] == 'e' && (c[j + 1].is_ascii_digit() || signed) {
            let end = digits_from(j + if signed { 2 } else { 1 });
            exponent = c[j + 1..end]
                .iter()
                .collect::<String>()
                .parse::<i32>()
                .unwrap();
            j = end;
        }
        let value: f64 = c[start..j].iter().collect::<String>().parse().unwrap();
        out.push((value, 0.5 * 10f64.powi(exponent - decimals as i32)));
        i = j;
    }
    out
}

/// The reproduction as JSON (what `loopsim reproduce dob --format json` prints; this is the
/// fastest reproduction, about 2 s): it parses with serde_json, each headline number is one of
/// the numbers its verdict line prints (to that number's printed digits), and the file reads back
/// through `Reproduction::from_json_file` as the same reproduction. A file that is not one is an
/// error located in it.
#[test]
fn the_json_carries_the_verdict_lines_numbers_and_reads_back() {
    let report = study().report();
    let json = report.to_json();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let text = report.to_markdown();
    let lines = common::verdict_lines(&text);
    let headlines = v["headlines"].as_array().unwrap();
    assert_eq!(headlines.len(), lines.len());
    let mut checked = 0;
    for (h, line) in headlines.iter().zip(&lines) {
        let (sandbox, paper) = (h["sandbox"].as_str().unwrap(), h["paper"].as_str().unwrap());
        assert!(
            line.contains(&format!("sandbox {sandbox}, paper {paper} (")),
            "{line}"
        );
        for (value, shown) in [(&h["sandbox_value"], sandbox), (&h["paper_value"], paper)] {
            let Some(x) = value.as_f64() else {
                assert!(value.is_null(), "{h}");
                continue;
            };
            // Within half a unit of the last printed digit, plus rounding of the parse itself.
            let printed = printed_numbers(shown);
            assert!(
                printed
                    .iter()
                    .any(|(p, half)| (x - p).abs() <= half * (1.0 + 1e-9)),
                "{x} is none of {printed:?} in `{shown}`"
            );
            checked += 1;
        }
    }
    // Four sandbox numbers (LMI margin, mean error, peak error, estimate RMS) and the paper's
    // two "→ 0"; the gains (matrices) and the paper's words carry none.
    assert_eq!(checked, 6, "{json}");
    assert_eq!(v["table"]["rows"].as_array().unwrap().len(), 6);
    assert_eq!(
        v["table"]["rows"][0][3].as_f64(),
        Some(study().run.peak_error),
        "the table's JSON number is the f64"
    );

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dob.json");
    std::fs::write(&path, &json).unwrap();
    let back = Reproduction::from_json_file(&path).unwrap();
    assert_eq!(back, report);
    assert_eq!(back.to_json(), json);

    std::fs::write(&path, "{\n  \"citation\": 3\n}\n").unwrap();
    let e = Reproduction::from_json_file(&path).unwrap_err().to_string();
    assert!(
        e.contains("dob.json:2:") && e.contains("not a reproduction"),
        "{e}"
    );
}
