//! Sweeps: the points of their axes, their tables (identical for any thread count and any
//! sharding, byte for byte), a bad point kept as that point's error, and URDF changes that reach
//! both plants exactly as an edited URDF file would.

use crate::common;

use std::path::{Path, PathBuf};

use loopsim::sweep::table::{Table, Values};
use loopsim::sweep::{RunOptions, Shard, Sweep};

/// A sweep file in `dir` over the bundled scenario `scenario`, with `body` after `[sweep]`.
fn sweep_file(dir: &Path, name: &str, scenario: &str, body: &str) -> PathBuf {
    let base = common::repo().join("scenarios").join(scenario);
    let path = dir.join(name);
    let text = format!(
        "[sweep]\nscenario = {:?}\n{body}",
        base.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// 24 short runs of the cart LQR on the analytic plant: a 3-value grid × 8 random draws, with
/// measurement noise so that each run's own seed matters.
const SMALL: &str = r#"seed = 11
samples = 8
expect = false
[sweep.converged]
theta = 0.05
[set]
"run.plants" = ["analytic"]
"run.duration_s" = 1.5
"noise" = { std = { theta = 1e-3 }, seed = 1 }
[[axis]]
key = "controller.q_diag.2"
values = [5.0, 10.0, 40.0]
[[axis]]
key = "initial.theta"
latin = { low = 0.1, high = 0.6 }
"#;

fn floats(t: &Table, name: &str) -> Vec<Option<f64>> {
    match &t
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .values
    {
        Values::F64(v) => v.clone(),
        other => panic!("{name} is {other:?}"),
    }
}

fn run(sweep: &Sweep, jobs: usize, shard: Option<Shard>) -> Table {
    sweep
        .run(&RunOptions {
            jobs,
            shard,
            ..RunOptions::default()
        })
        .unwrap()
}

#[test]
fn a_table_is_the_same_on_one_thread_or_two() {
    let dir = tempfile::tempdir().unwrap();
    let path = sweep_file(dir.path(), "small.toml", "cart_pendulum_lqr.toml", SMALL);
    let sweep = Sweep::load(&path).unwrap();
    assert_eq!(sweep.len(), 24);
    let one = run(&sweep, 1, None);
    let two = run(&sweep, 2, None);
    assert_eq!(one, two);
    // The runs measured something real: every run converged from θ0 ≤ 0.6 rad, and the final
    // states differ from run to run (different gains, tilts and noise seeds).
    let finals = floats(&one, "analytic.final.theta");
    assert!(
        finals.iter().all(|v| v.is_some_and(|v| v.abs() < 0.05)),
        "{finals:?}"
    );
    let mut distinct: Vec<u64> = finals.iter().map(|v| v.unwrap().to_bits()).collect();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 24);
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    for (t, p) in [(&one, &a), (&two, &b)] {
        t.write_parquet(&p.with_extension("parquet")).unwrap();
        t.write_csv(&p.with_extension("csv")).unwrap();
    }
    for ext in ["parquet", "csv"] {
        let bytes = |p: &Path| std::fs::read(p.with_extension(ext)).unwrap();
        assert_eq!(bytes(&a), bytes(&b), "{ext} files differ");
    }
}

#[test]
fn three_shards_merge_into_the_unsharded_table_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let path = sweep_file(dir.path(), "small.toml", "cart_pendulum_lqr.toml", SMALL);
    let sweep = Sweep::load(&path).unwrap();
    let whole = run(&sweep, 2, None);
    let whole_path = dir.path().join("whole.parquet");
    whole.write_parquet(&whole_path).unwrap();
    let mut shards = Vec::new();
    for k in 0..3 {
        let t = run(&sweep, 1, Some(Shard { index: k, count: 3 }));
        assert_eq!(t.rows(), 8);
        let p = dir.path().join(format!("shard-{k}.parquet"));
        t.write_parquet(&p).unwrap();
        shards.push((p.clone(), Table::read_parquet(&p).unwrap()));
    }
    let merged = Table::merge(shards).unwrap();
    let merged_path = dir.path().join("merged.parquet");
    merged.write_parquet(&merged_path).unwrap();
    assert_eq!(
        std::fs::read(&whole_path).unwrap(),
        std::fs::read(&merged_path).unwrap()
    );
    let (a, b) = (dir.path().join("whole.csv"), dir.path().join("merged.csv"));
    whole.write_csv(&a).unwrap();
    merged.write_csv(&b).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn a_bad_point_is_that_points_error_and_the_others_run() {
    let dir = tempfile::tempdir().unwrap();
    let body = r#"expect = false
[set]
"run.plants" = ["analytic"]
"run.duration_s" = 1.0
[[axis]]
key = "physics.dt_s"
values = [0.001, -0.001, 0.0005]
"#;
    let path = sweep_file(dir.path(), "bad.toml", "cart_pendulum_lqr.toml", body);
    let t = run(&Sweep::load(&path).unwrap(), 2, None);
    let Values::Str(errors) = &t.column("error").unwrap().values else {
        panic!("error is not text")
    };
    assert!(errors[0].is_none() && errors[2].is_none(), "{errors:?}");
    let e = errors[1].as_deref().unwrap();
    assert!(e.contains("dt_s"), "{e}");
    let finals = floats(&t, "analytic.final.theta");
    assert!(finals[0].is_some() && finals[1].is_none() && finals[2].is_some());
}

/// The URDF of the cart-pendulum with the pole's mass written as `mass`, beside the original.
fn urdf_with_pole_mass(dir: &Path, mass: &str) -> PathBuf {
    let original = common::repo().join("urdf/cart_pendulum.urdf");
    let text = std::fs::read_to_string(&original).unwrap();
    let from = r#"<mass value="0.051"/>"#;
    assert_eq!(text.matches(from).count(), 1);
    let path = dir.join("cart_pendulum_heavy.urdf");
    std::fs::write(
        &path,
        text.replace(from, &format!(r#"<mass value="{mass}"/>"#)),
    )
    .unwrap();
    path
}

#[test]
fn a_urdf_change_reaches_both_plants_as_an_edited_file_does() {
    let dir = tempfile::tempdir().unwrap();
    // ×1.3 of 0.051 kg, as the sweep computes it and prints it into the URDF.
    let heavy = urdf_with_pole_mass(dir.path(), &(0.051_f64 * 1.3).to_string());
    let body = r#"redesign = true
expect = false
[set]
"run.duration_s" = 2.0
[[axis]]
key = "urdf.link.pole.mass"
values = [1.0, 1.3]
relative = true
"#;
    let path = sweep_file(dir.path(), "mass.toml", "cart_pendulum_lqr.toml", body);
    let sweep = Sweep::load(&path).unwrap();
    let by_sweep = loopsim::runner::run_kept(&sweep.scenario(1).unwrap(), None).unwrap();
    let by_file = common::run_quiet(&common::scenario(
        "cart_pendulum_lqr.toml",
        &[
            ("../urdf/cart_pendulum.urdf", heavy.to_str().unwrap()),
            ("duration_s = 5.0", "duration_s = 2.0"),
        ],
    ));
    for (a, b) in common::both_plants(&by_sweep)
        .iter()
        .zip(common::both_plants(&by_file))
    {
        assert_eq!(a.plant, b.plant);
        assert_eq!(
            a.states, b.states,
            "{:?} differs from the edited file",
            a.plant
        );
    }
    let nominal = loopsim::runner::run_kept(&sweep.scenario(0).unwrap(), None).unwrap();
    for (h, n) in common::both_plants(&by_sweep)
        .iter()
        .zip(common::both_plants(&nominal))
    {
        assert_ne!(
            h.final_state(),
            n.final_state(),
            "{:?}: the mass changed nothing",
            h.plant
        );
    }
}

#[test]
fn without_redesign_the_gain_is_the_nominal_one() {
    let dir = tempfile::tempdir().unwrap();
    let body = r#"expect = false
[set]
"run.plants" = ["analytic"]
[[axis]]
key = "urdf.link.pole.mass"
values = [1.0, 1.3]
relative = true
"#;
    let path = sweep_file(dir.path(), "robust.toml", "cart_pendulum_lqr.toml", body);
    // The controller of the nominal (×1.0) and of the heavy (×1.3) run, as it describes itself.
    let controllers = |path: &Path| -> (String, String) {
        let sweep = Sweep::load(path).unwrap();
        let describe = |i| {
            sweep
                .scenario(i)
                .unwrap()
                .build()
                .unwrap()
                .controller
                .describe()
        };
        (describe(0), describe(1))
    };
    let (nominal, heavy) = controllers(&path);
    assert_eq!(nominal, heavy);
    let redesigned = std::fs::read_to_string(&path)
        .unwrap()
        .replace("expect = false", "expect = false\nredesign = true");
    std::fs::write(&path, redesigned).unwrap();
    let (nominal, heavy) = controllers(&path);
    assert_ne!(nominal, heavy);
}

fn loopsim(args: &[&str], dir: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn the_command_line_shards_merges_and_refuses_bad_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let path = sweep_file(dir.path(), "small.toml", "cart_pendulum_lqr.toml", SMALL);
    let p = path.to_str().unwrap();
    let out = loopsim(&["sweep", p, "--jobs", "2", "--out", "whole"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("24 of 24 runs"), "{text}");
    for k in 0..2 {
        let shard = format!("{k}/2");
        let out = loopsim(&["sweep", p, "--jobs", "1", "--shard", &shard], dir.path());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = loopsim(
        &[
            "sweep",
            "merge",
            "merged",
            "small.shard-0-of-2",
            "small.shard-1-of-2.parquet",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for ext in ["parquet", "csv"] {
        let read = |name: &str| std::fs::read(dir.path().join(format!("{name}.{ext}"))).unwrap();
        assert_eq!(read("whole"), read("merged"), "{ext}");
    }
    // A shard out of range, a key the sweep file does not know, a key every run sets wrongly.
    let out = loopsim(&["sweep", p, "--shard", "2/2"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let bad = sweep_file(
        dir.path(),
        "typo.toml",
        "cart_pendulum_lqr.toml",
        "sead = 3\n",
    );
    let out = loopsim(&["sweep", bad.to_str().unwrap()], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("typo.toml:3") && err.contains("sead"), "{err}");
    let body = "expect = false\n[[axis]]\nkey = \"controler.q_diag.2\"\nvalues = [1.0, 2.0]\n";
    let bad = sweep_file(dir.path(), "wrong_key.toml", "cart_pendulum_lqr.toml", body);
    let out = loopsim(&["sweep", bad.to_str().unwrap()], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("controler"), "{err}");
}

/// A sweep's runs share one parse of their unedited URDF (`robots::urdf_cache`; the parse was
/// 42 % of a short run), on any number of threads, and a URDF edited between two sweeps of the
/// same process is read anew: the second sweep sees the heavier pole (its runs end elsewhere).
#[test]
fn a_sweeps_runs_share_one_parse_of_their_urdf_and_an_edited_file_is_read_again() {
    use loopsim::robots::urdf_cache::times_parsed;
    let dir = common::repo_copy();
    let scenario = dir.path().join("scenarios/lqr.toml");
    std::fs::copy(
        common::repo().join("scenarios/cart_pendulum_lqr.toml"),
        &scenario,
    )
    .unwrap();
    let urdf = dir.path().join("urdf/cart_pendulum.urdf");
    let path = dir.path().join("parse_once.toml");
    std::fs::write(
        &path,
        format!(
            "[sweep]\nscenario = {:?}\nexpect = false\n[set]\n\"run.duration_s\" = 0.2\n\
             [[axis]]\nkey = \"initial.theta\"\nlinspace = {{ from = 0.0, to = 0.3, n = 40 }}\n",
            scenario.display().to_string()
        ),
    )
    .unwrap();
    let sweep = Sweep::load(&path).unwrap();
    let first = run(&sweep, 2, None);
    assert_eq!(first.rows(), 40);
    assert_eq!(times_parsed(&urdf), 1, "40 runs on 2 threads, one parse");
    let light = floats(&first, "physics.final.theta");

    let text = std::fs::read_to_string(&urdf).unwrap();
    let heavy = text.replacen(r#"<mass value="0.051"/>"#, r#"<mass value="0.2"/>"#, 1);
    assert_ne!(text, heavy);
    std::fs::write(&urdf, heavy).unwrap();
    let second = run(&Sweep::load(&path).unwrap(), 2, None);
    assert_eq!(times_parsed(&urdf), 2, "the edited file parsed once more");
    let moved = floats(&second, "physics.final.theta");
    assert!(
        light.iter().zip(&moved).skip(1).all(|(a, b)| a != b),
        "the heavier pole changes every run that starts tilted"
    );
}
