//! How far one ulp of controller output carries in each bundled scenario (docs/validation.md).
//!
//! ```text
//! cargo run --release --example ulp_sensitivity [-- SCENARIO.toml …]
//! ```
//!
//! Each scenario runs twice on every plant it names: as written, and with every controller
//! output nudged up by one unit in the last place (`f64::next_up`) at every sample — the size of
//! the difference between two BLAS kernels that sum a dot product in another order (the Python
//! controller path with numpy, an LMI solved on another CPU). It prints one row per scenario and
//! plant: max over the run of |x_nudged − x| for the state that moves most, relative to that
//! state's own peak, and when (within 10 %) the difference first exceeds 1e-9 of that peak.
//! Without arguments it takes every `scenarios/*.toml`.

use std::path::{Path, PathBuf};

use loopsim::control::Controller;
use loopsim::runner::run_scenario_plants;
use loopsim::scenario::Scenario;
use loopsim::sim::Trace;
use nalgebra::DVector;

/// The scenario's controller with each output component moved up by one ulp.
struct Nudged(Box<dyn Controller>);

impl Controller for Nudged {
    fn period_s(&self) -> f64 {
        self.0.period_s()
    }
    fn describe(&self) -> String {
        format!("{} (+1 ulp)", self.0.describe())
    }
    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64> {
        self.0.update(t_s, x).map(f64::next_up)
    }
    fn update_into(&mut self, t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        self.0.update_into(t_s, x, u);
        u.apply(|v| *v = v.next_up());
    }
    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(Nudged(self.0.clone_box()))
    }
    fn signal_names(&self) -> Vec<String> {
        self.0.signal_names()
    }
    fn signal_values(&self, out: &mut Vec<f64>) {
        self.0.signal_values(out);
    }
}

/// The largest |a − b| of any state over the common samples, that state's name and its peak
/// |a|, and the first time the difference passes 1e-9 of that peak.
struct Spread {
    state: String,
    max_abs: f64,
    peak: f64,
    first_visible_s: Option<f64>,
}

fn spread(a: &Trace, b: &Trace) -> Spread {
    let mut best = Spread {
        state: String::new(),
        max_abs: -1.0,
        peak: 0.0,
        first_visible_s: None,
    };
    for (i, name) in a.state_names.iter().enumerate() {
        let (xa, xb) = (&a.states[i], &b.states[i]);
        let n = xa.len().min(xb.len());
        let peak = xa.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let d = (0..n).fold(0.0_f64, |m, k| m.max((xa[k] - xb[k]).abs()));
        let rel = |d: f64| d / peak.max(f64::MIN_POSITIVE);
        if rel(d) > rel(best.max_abs.max(0.0)) || best.max_abs < 0.0 {
            let first = (0..n)
                .find(|&k| (xa[k] - xb[k]).abs() > 1e-9 * peak)
                .map(|k| a.t_s[k]);
            best = Spread {
                state: name.clone(),
                max_abs: d,
                peak,
                first_visible_s: first,
            };
        }
    }
    best
}

fn scenarios(args: Vec<String>) -> Vec<PathBuf> {
    if !args.is_empty() {
        return args.into_iter().map(PathBuf::from).collect();
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    found.sort();
    found
}

fn main() -> Result<(), loopsim::Error> {
    println!("| scenario | duration | plant | state | max |Δ| | peak | max |Δ| / peak | Δ > 1e-9·peak from |");
    println!("|---|---:|---|---|---:|---:|---:|---:|");
    for path in scenarios(std::env::args().skip(1).collect()) {
        let scenario = Scenario::load(&path)?;
        let mut setup = scenario.build()?;
        let opts = setup.loop_options(&scenario.file);
        let plain = run_scenario_plants(&scenario, &setup, &opts)?;
        setup.controller = Box::new(Nudged(setup.controller.clone_box()));
        let nudged = run_scenario_plants(&scenario, &setup, &opts)?;
        for (a, b) in plain.iter().zip(&nudged) {
            let s = spread(a, b);
            let from = s
                .first_visible_s
                .map_or("never".to_string(), |t| format!("{t:.2} s"));
            println!(
                "| {} | {} s | {} | {} | {:.1e} | {:.3} | {:.1e} | {from} |",
                scenario.name(),
                scenario.file.run.duration_s,
                a.plant.name(),
                s.state,
                s.max_abs,
                s.peak,
                s.max_abs / s.peak.max(f64::MIN_POSITIVE),
            );
        }
    }
    Ok(())
}
