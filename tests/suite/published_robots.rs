//! The 69 robot URDFs of `example-robot-data` 6.0.0 (PyPI; installed by `scripts/setup.sh` under
//! `target/published-robots/`), each loaded as shipped into a scenario of the generic model: a
//! passive release (zero input) of 0.2 s at 1 ms on both plants. Every file must validate and
//! run, except those whose refusal is a genuine defect of the file, named below with the reason
//! and the words the refusal must say. Nothing is edited: the reading is what ROS's is, with a
//! warning for every liberty (docs/robots.md, "Published URDFs").

use std::path::{Path, PathBuf};

use loopsim::scenario::Scenario;

/// Where `scripts/setup.sh` installs the package (`pip install --no-deps --target`).
fn robots_dir() -> PathBuf {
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
        "one rigid body and no joint: nothing moves until floating bases exist",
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
const DIVERGES: &[(&str, &str, &str, &str)] = &[
    (
        "finger_edu_description/robots/finger_edu.urdf",
        "physics",
        "finger_upper_to_middle_joint_dot",
        "rapier's plant on light links (issue 29's light-link error, not found yet); the twin runs",
    ),
    (
        "icub_description/robots/icub.urdf",
        "analytic",
        "became NaN",
        "links with mass and a zero inertia tensor (`head`: 1.34 kg, moments ±2.4e-35) leave the \
         twin's joint-space inertia singular away from q = 0; rapier's plant runs",
    ),
];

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
        (Ok(r), None) => r.divergence().map(|d| format!("{rel}: diverged: {d:?}")),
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

#[test]
fn every_published_urdf_loads_as_shipped_and_runs_on_both_plants() {
    let dir = robots_dir();
    let files = urdfs(&dir);
    assert_eq!(
        files.len(),
        69,
        "example-robot-data 6.0.0 ships 69 URDFs: {files:?}"
    );
    let tmp = tempfile::tempdir().unwrap();
    let problems: Vec<String> = files
        .iter()
        .filter_map(|rel| check(&dir, rel, tmp.path()))
        .collect();
    assert!(
        problems.is_empty(),
        "{} of {} published URDFs:\n{}",
        problems.len(),
        files.len(),
        problems.join("\n")
    );
}
