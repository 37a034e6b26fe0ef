//! The 69 robot URDFs of `example-robot-data` 6.0.0 (PyPI; installed by `scripts/setup.sh` under
//! `target/published-robots/`), each loaded as shipped into a scenario of the generic model: a
//! passive release (zero input) of 0.2 s at 1 ms on both plants. Every file must validate and
//! run, except those whose refusal is a genuine defect of the file, named below with the reason
//! and the words the refusal must say; and the two plants must agree to 5e-3 rad over the first
//! 0.1 s, except where a light link whips round fast and the physics' first-order step error is
//! shown to be the reason (named below). Nothing is edited: the reading is what ROS's is, with a
//! warning for every liberty (docs/robots.md, "Published URDFs").

use std::path::{Path, PathBuf};

use loopsim::scenario::Scenario;

/// Where `scripts/setup.sh` installs the package (`pip install --no-deps --target`).
pub fn robots_dir() -> PathBuf {
    let dir = crate::common::repo().join(
        "target/published-robots/example-robot-data-6.0.0/cmeel.prefix/share/example-robot-data/robots",
    );
    assert!(
        dir.is_dir(),
        "{} is missing: run `bash scripts/setup.sh`, which installs example-robot-data 6.0.0 from PyPI there",
        dir.display()
    );
    dir
}

/// The package's URDFs, relative to its `robots/` folder, sorted.
fn urdfs(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

/// Files whose refusal is a defect of the file itself: (path, why, words the error must hold).
const DEFECTS: &[(&str, &str, &str)] = &[
    (
        "alex_description/urdf/alex_psyonic_hands.urdf",
        "a <mimic> names `index_q1`, a joint the file does not have",
        "names a joint `index_q1` that does not exist",
    ),
    (
        "hector_description/robots/quadrotor_base.urdf",
        "one rigid body and no joint: on a fixed base nothing moves (it flies with base = \"floating\": scenarios/hector_hover.toml)",
        "no moving joint",
    ),
    (
        "romeo_description/urdf/romeo.urdf",
        "the finger chain on `LHand` carries no mass at all: its motion is undefined",
        "have zero mass",
    ),
    (
        "tiago_description/robots/tiago.urdf",
        "link `base_antenna_left_link`'s tensor has the eigenvalue −3.5e-8 of 9.1e-8 kg·m²: not a body",
        "not positive semi-definite",
    ),
    (
        "tiago_description/robots/tiago_dual.urdf",
        "the same antenna tensor as tiago.urdf",
        "not positive semi-definite",
    ),
    (
        "tiago_description/robots/tiago_no_hand.urdf",
        "the same antenna tensor as tiago.urdf",
        "not positive semi-definite",
    ),
    (
        "ur_description/urdf/ur3.urdf",
        "a <robot> without a single <link>",
        "no <link>",
    ),
    (
        "romeo_description/urdf/romeo_laas_small.urdf",
        "link `body`'s inertia tensor has the eigenvalue −0.0213 kg·m²: not a body",
        "not positive semi-definite",
    ),
];

/// Files that load but on which one plant diverges within the 0.2 s, asserted to diverge
/// there (and only there) so that a fix is noticed: (path, plant, the state named, why).
const DIVERGES: &[(&str, &str, &str, &str)] = &[(
    "icub_description/robots/icub.urdf",
    "analytic",
    "became NaN",
    "links with mass and a zero inertia tensor (`head`: 1.34 kg, moments ±2.4e-35) leave the \
         twin's joint-space inertia singular away from q = 0; rapier's plant runs",
)];

/// The bound on |physics − twin| over the joint positions in the first 0.1 s (the issue's).
const AGREEMENT_RAD: f64 = 5e-3;
const AGREEMENT_OVER_S: f64 = 0.1;

/// Files on which the plants part by more than [`AGREEMENT_RAD`] within 0.1 s at 1 ms because a
/// light link whips round fast (SO-100's wrist at 10 rad/s after 0.1 s, B1-Z1's arm): rapier's
/// first-order step error, asserted to be that: above the bound at 1 ms, and at a quarter of the
/// step at most [`QUARTER_STEP_RATIO`] of it. (path, the joint, measured at 1 ms, at 0.25 ms.)
/// The twin agrees with Pinocchio's ABA on both (bench/rbd).
const STEP_LIMITED: &[(&str, &str, f64, f64)] = &[
    (
        "so_arm_description/urdf/so100.urdf",
        "wrist_flex",
        7.54e-3,
        1.89e-3,
    ),
    ("b1_description/urdf/b1-z1.urdf", "joint4", 7.70e-3, 1.69e-3),
];

/// A first-order error falls 4× with a 4× shorter step: measured 3.99 (SO-100) and 4.56
/// (B1-Z1); 0.35 leaves room for the twin's and the limit stops' own share.
const QUARTER_STEP_RATIO: f64 = 0.35;

/// The largest |physics − twin| over the position states up to `until_s`, and its state.
fn early_disagreement(r: &loopsim::runner::RunReport, until_s: f64) -> (f64, String) {
    use loopsim::plant::PlantKind;
    let [a, b] = &r.traces[..] else {
        panic!(
            "expected a physics and an analytic trace, got {}",
            r.traces.len()
        );
    };
    assert_eq!(
        (a.plant, b.plant),
        (PlantKind::Physics, PlantKind::Analytic)
    );
    assert_eq!(a.t_s.len(), b.t_s.len(), "both plants ran the whole run");
    let mut worst = (0.0, String::new());
    for (i, name) in a.state_names.iter().enumerate() {
        if name.ends_with("_dot") {
            continue;
        }
        for k in 0..a.t_s.len() {
            let d = (a.states[i][k] - b.states[i][k]).abs();
            if a.t_s[k] <= until_s + 1e-12 && d > worst.0 {
                worst = (d, name.clone());
            }
        }
    }
    worst
}

/// Whether the plants agree to [`AGREEMENT_RAD`] over the first [`AGREEMENT_OVER_S`], or part
/// as [`STEP_LIMITED`] names (the run of `path` again at a quarter of the step): the problem, if
/// not.
fn agreement_problem(rel: &str, path: &Path, r: &loopsim::runner::RunReport) -> Option<String> {
    let (d, state) = early_disagreement(r, AGREEMENT_OVER_S);
    let Some((_, joint, measured, _)) = STEP_LIMITED.iter().find(|(p, ..)| *p == rel) else {
        return (d > AGREEMENT_RAD).then(|| {
            format!("{rel}: physics − twin {d:.3e} rad at {state} within {AGREEMENT_OVER_S} s (bound {AGREEMENT_RAD:e})")
        });
    };
    if d <= AGREEMENT_RAD {
        return Some(format!(
            "{rel}: named step-limited ({joint}, {measured:e}) but agrees to {d:.3e} ({state}): take it off the list"
        ));
    }
    let text = std::fs::read_to_string(path).unwrap() + "[physics]\ndt_s = 0.00025\n";
    std::fs::write(path, text).unwrap();
    let quarter = loopsim::runner::run_recording_to(&Scenario::load(path).unwrap(), None).unwrap();
    let (d4, state4) = early_disagreement(&quarter, AGREEMENT_OVER_S);
    eprintln!("{rel}: physics − twin {d:.3e} ({state}) at 1 ms, {d4:.3e} ({state4}) at 0.25 ms");
    (d4 > QUARTER_STEP_RATIO * d).then(|| {
        format!("{rel}: physics − twin {d:.3e} at 1 ms and {d4:.3e} at 0.25 ms: not the step's first-order error")
    })
}

fn scenario_text(urdf: &Path) -> String {
    format!(
        "name = \"published\"\n[model]\nkind = \"urdf\"\nurdf = \"{}\"\n[run]\nduration_s = 0.2\n\
         [controller]\nkind = \"constant\"\nperiod_s = 0.001\n",
        urdf.display()
    )
}

/// What went wrong with one file, or `None` when it validated and ran (or was refused as its
/// defect says).
fn check(dir: &Path, rel: &str, tmp: &Path) -> Option<String> {
    let urdf = dir.join(rel);
    let path = tmp.join(format!("{}.toml", rel.replace('/', "_")));
    std::fs::write(&path, scenario_text(&urdf)).unwrap();
    let defect = DEFECTS.iter().find(|(p, ..)| *p == rel);
    let validated = loopsim::validate::validate(&path);
    match (defect, &validated) {
        (Some((_, _, words)), Err(e)) => {
            let msg = e.to_string();
            return (!msg.contains(words))
                .then(|| format!("{rel}: refused, but not for `{words}`: {msg}"));
        }
        (Some(_), Ok(_)) => return Some(format!("{rel}: named as a defect but validates")),
        (None, Err(e)) => return Some(format!("{rel}: validate refused: {e}")),
        (None, Ok(_)) => {}
    }
    let s = Scenario::load(&path).unwrap();
    let known = DIVERGES.iter().find(|(p, ..)| *p == rel);
    match (loopsim::runner::run_recording_to(&s, None), known) {
        (Err(e), _) => Some(format!("{rel}: run refused: {e}")),
        (Ok(r), None) => r
            .divergence()
            .map(|d| format!("{rel}: diverged: {d:?}"))
            .or_else(|| agreement_problem(rel, &path, &r)),
        (Ok(r), Some((_, plant, state, _))) => {
            let text: Vec<String> = r.divergences().iter().map(|d| d.to_string()).collect();
            let as_known = text.len() == 1 && text[0].contains(plant) && text[0].contains(state);
            (!as_known).then(|| {
                format!(
                    "{rel}: expected the {plant} plant alone to diverge ({state}), got {text:?}"
                )
            })
        }
    }
}

/// The files are checked in this many tests (file i in shard i mod SHARDS), so that the test
/// harness spreads them over its threads: the heaviest (Centauro, TALOS, TIAGo Pro: 35–40 s of
/// one core each, the twin taking up to 1000 RK4 substeps per step) are neighbours in sorted
/// order and land in different shards.
const SHARDS: usize = 8;

/// Checks shard `k` of the package's URDFs; panics listing every file that went wrong.
fn check_shard(k: usize) {
    let dir = robots_dir();
    let files = urdfs(&dir);
    let tmp = tempfile::tempdir().unwrap();
    let problems: Vec<String> = files
        .iter()
        .enumerate()
        .filter(|(i, _)| i % SHARDS == k)
        .filter_map(|(_, rel)| check(&dir, rel, tmp.path()))
        .collect();
    assert!(
        problems.is_empty(),
        "{} published URDFs of shard {k}:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_package_ships_69_urdfs_and_every_named_file_is_one_of_them() {
    let files = urdfs(&robots_dir());
    assert_eq!(
        files.len(),
        69,
        "example-robot-data 6.0.0 ships 69 URDFs: {files:?}"
    );
    let named = DEFECTS
        .iter()
        .map(|d| d.0)
        .chain(DIVERGES.iter().map(|d| d.0))
        .chain(STEP_LIMITED.iter().map(|d| d.0));
    for rel in named {
        assert!(
            files.iter().any(|f| f == rel),
            "{rel} is not in the package"
        );
    }
}

macro_rules! shards {
    ($($name:ident = $k:literal),*) => {$(
        /// Every published URDF of this shard validates and runs 0.2 s on both plants (or is
        /// refused or diverges as named above).
        #[test]
        fn $name() {
            check_shard($k);
        }
    )*};
}

shards!(
    urdfs_of_shard_0_load_as_shipped_and_run_on_both_plants = 0,
    urdfs_of_shard_1_load_as_shipped_and_run_on_both_plants = 1,
    urdfs_of_shard_2_load_as_shipped_and_run_on_both_plants = 2,
    urdfs_of_shard_3_load_as_shipped_and_run_on_both_plants = 3,
    urdfs_of_shard_4_load_as_shipped_and_run_on_both_plants = 4,
    urdfs_of_shard_5_load_as_shipped_and_run_on_both_plants = 5,
    urdfs_of_shard_6_load_as_shipped_and_run_on_both_plants = 6,
    urdfs_of_shard_7_load_as_shipped_and_run_on_both_plants = 7
);

/// Every mesh a running robot's `<visual>` or `<collision>` names is found (`package://` through
/// the URDF's ancestors: the package's `package.xml`) and read: all of them, none skipped.
#[test]
fn every_mesh_of_the_running_robots_is_found_and_read() {
    let dir = robots_dir();
    let (mut visuals, mut collisions, mut robots) = (0, 0, 0);
    for rel in urdfs(&dir) {
        if DEFECTS.iter().any(|(p, ..)| *p == rel) {
            continue;
        }
        let mut robot = loopsim::robot::RobotDescription::load(&dir.join(&rel)).unwrap();
        robot
            .load_meshes(&loopsim::robot::mesh::PackagePaths::default())
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        // Each mesh named is among those read, with triangles whose indices name its vertices.
        let read = |filename: &str, what: &str| {
            let m = robot
                .meshes
                .get(filename)
                .unwrap_or_else(|| panic!("{rel}: {what} mesh {filename} not read"));
            let n = m.vertices.len() as u32;
            assert!(
                !m.triangles.is_empty() && m.triangles.iter().flatten().all(|i| *i < n),
                "{rel}: {what} mesh {filename}: {} triangles over {n} vertices",
                m.triangles.len()
            );
        };
        for link in &robot.urdf.links {
            let visual = link.visual.iter().map(|v| (&v.geometry, "visual"));
            let collision = link.collision.iter().map(|c| (&c.geometry, "collision"));
            for (g, what) in visual.chain(collision) {
                let urdf_rs::Geometry::Mesh { filename, .. } = g else {
                    continue;
                };
                read(filename, what);
                match what {
                    "visual" => visuals += 1,
                    _ => collisions += 1,
                }
            }
        }
        robots += 1;
    }
    eprintln!(
        "{robots} robots: {visuals} mesh visuals and {collisions} mesh collisions, every one read"
    );
    // The pinned package (6.0.0) holds exactly these: 61 robots that load, 1,150 mesh visuals and
    // 758 mesh collisions among them.
    assert_eq!((robots, visuals, collisions), (61, 1150, 758));
}
