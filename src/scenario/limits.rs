//! The numbers a scenario may hold and the work a run may ask for: per-key sanity bounds (every
//! number is also finite), the budget of solver work and the memory of what a run records.
//!
//! Bounds are sanity bounds, not physics: they reject values no model here can use (±1e308, a
//! negative duration, a billion solver iterations) at the key, before anything runs. Finer
//! checks (a period that is a whole multiple of the step, a friction coefficient ≥ 0) stay next to
//! the code that uses the value.

use crate::tomlfile::numbers::{Bound, Number};

/// Largest magnitude of any number in a scenario or gains file. The bundled scenarios' largest
/// is 450 (a joint gain; 1e6 is the default `state_bound`): 1e9 leaves a wide headroom over any
/// gain, weight or SI parameter of these robot-scale models, while the product of two such
/// numbers (1e18) and its square (1e36) stay far inside f64's range (1.8e308), so no single value
/// can overflow a model's arithmetic. ±1e308 and 1e300 are typos or probes.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Longest time any `_s` key may name: 1e6 s (11.6 days) against the bundled longest run of 60 s;
/// the work budget below bounds what a run can actually do.
pub const MAX_TIME_S: f64 = 1e6;

/// Most rapier solver iterations per step: the bundled scenarios use 4 (default) and 16; 1000 is
/// 60× that, beyond any accuracy gain (rapier's substep error is first order: 1000 substeps of
/// a 1 ms step are 1 µs each).
pub const MAX_SOLVER_ITERATIONS: f64 = 1000.0;

/// Largest gravity, m/s²: about 100 g (the bundled scenarios use 9.8–9.81).
pub const MAX_GRAVITY_M_S2: f64 = 1000.0;

/// Largest Coulomb friction coefficient: rubber on concrete is about 1; 100 is unphysical already.
pub const MAX_FRICTION: f64 = 100.0;

/// Budget of physics work per run: steps × solver iterations (the physics plant's cost; an
/// analytic-only run counts its steps). The bundled scenarios need at most 160 000
/// (`two_wheel_push.toml`: 10 000 steps × 16); 1e8 is 625× that, about 3–5 minutes at the
/// measured 0.4–0.6 M iteration-steps/s — bounded, and long runs remain possible.
pub const WORK_BUDGET: f64 = 1e8;

/// Budget of what a run keeps in memory while it runs: recorded samples × series × 8 bytes, per
/// plant, plus the pre-sampled disturbance and the delay buffers (one value per step). By this
/// estimate the bundled scenarios hold at most about 18 MB (`cart_pendulum_pdc_*_perturbed`:
/// 60 002 samples × 37 series × 8 bytes; the 3-RRR about 12 MB: 8002 × ~96 × 2 plants); 512 MiB
/// is about 29× that and keeps a run well inside a small machine's memory.
pub const MEMORY_BUDGET_BYTES: f64 = 512.0 * 1024.0 * 1024.0;

/// Tables whose keys are names (states, inputs), so their entries take the table's bound.
const NAME_MAPS: [&str; 7] = [
    "initial",
    "operating_point",
    "max_diff",
    "final_abs_max",
    "peak_input_max",
    "settling_time_s_max",
    "std",
];

/// The key that decides a number's bound: its own key, or the table's for a map of names.
fn role(keys: &[String]) -> &str {
    let named: Vec<&str> = keys
        .iter()
        .map(String::as_str)
        .filter(|k| k.parse::<usize>().is_err())
        .collect();
    match named.as_slice() {
        [.., map, _] if NAME_MAPS.contains(map) => map,
        [.., last] => last,
        [] => "",
    }
}

/// The bound on a scenario number, by its key (see docs/scenarios.md).
pub fn scenario_bound(n: &Number) -> Bound {
    const ANY: Bound = Bound::magnitude(
        MAX_MAGNITUDE,
        "magnitudes beyond 1e9 overflow the models' arithmetic",
    );
    const TIME: Bound = Bound::non_negative(
        MAX_TIME_S,
        "a time in seconds from the start of the run (at most 1e6 s)",
    );
    const DURATION: Bound =
        Bound::positive(MAX_TIME_S, "a positive duration in seconds (at most 1e6 s)");
    const SPREAD: Bound = Bound::non_negative(
        MAX_MAGNITUDE,
        "a bound, tolerance or frequency is never negative",
    );
    match role(&n.keys) {
        "duration_s" | "dt_s" | "period_s" => DURATION,
        "start_s" | "delay_s" | "sensor_delay_s" | "actuator_delay_s" | "settling_time_s_max" => {
            TIME
        }
        // Seeds are any u64 (serde rejects negative ones with its own located error).
        "seed" => Bound::magnitude(f64::MAX, "a seed"),
        "solver_iterations" => Bound::between(
            1.0,
            MAX_SOLVER_ITERATIONS,
            "rapier's solver iterations per step (4 by default; beyond 1000 nothing is gained)",
        ),
        "every" => Bound::between(1.0, MAX_MAGNITUDE, "record every n-th step, n ≥ 1"),
        "sensor_delay_samples" | "actuator_delay_samples" | "premise" => {
            Bound::non_negative(MAX_MAGNITUDE, "a count or an index")
        }
        "state_bound" => Bound::positive(MAX_MAGNITUDE, "the divergence bound on |state|"),
        "gravity_m_s2" => Bound::non_negative(
            MAX_GRAVITY_M_S2,
            "gravity's magnitude along −z in m/s² (at most about 100 g)",
        ),
        "floor_friction" => Bound::magnitude(
            MAX_FRICTION,
            "a Coulomb friction coefficient (rubber ≈ 1; its sign is checked with the floor)",
        ),
        "max_diff" | "final_abs_max" | "peak_input_max" | "settling_band" | "attenuation_max"
        | "golden_abs_tol" | "golden_rel_tol" | "frequency_hz" => SPREAD,
        // Noise levels and variances ([noise] std, [sensors]), the motor's parameters and the
        // membership widths have their own sign checks next to the code that uses them.
        _ => ANY,
    }
}

/// What a run will keep in memory, in bytes (see [`MEMORY_BUDGET_BYTES`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemoryEstimate {
    /// Recorded samples per plant.
    pub samples: f64,
    /// Series recorded per plant (states, commands, inputs, 7 per link pose, signals).
    pub series: f64,
    pub plants: f64,
    /// Values held per physics step (pre-sampled disturbance, delay buffers).
    pub per_step_values: f64,
    pub steps: f64,
    /// Values held in buffers of fixed size (delay lines).
    pub buffer_values: f64,
}

impl MemoryEstimate {
    pub fn bytes(&self) -> f64 {
        8.0 * (self.samples * self.series * self.plants
            + self.per_step_values * self.steps
            + self.buffer_values)
    }

    /// The smallest `[recording] every` that keeps the recording within the budget, if one does.
    pub fn every_that_fits(&self) -> Option<f64> {
        let room =
            MEMORY_BUDGET_BYTES / 8.0 - self.per_step_values * self.steps - self.buffer_values;
        let per_sample = self.series * self.plants;
        // floor(steps / every) + 2 samples (the first and the last are always kept) must fit.
        if room <= per_sample * 3.0 {
            return None;
        }
        Some((self.steps / (room / per_sample - 2.0)).ceil().max(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn number(keys: &[&str], value: f64) -> Number {
        Number {
            keys: keys.iter().map(|k| k.to_string()).collect(),
            value,
            integer: false,
            span: None,
        }
    }

    #[test]
    fn map_entries_take_their_table_s_bound_and_keys_their_own() {
        assert_eq!(role(&number(&["noise", "std", "theta"], 0.0).keys), "std");
        assert_eq!(role(&number(&["disturbance", "std"], 0.0).keys), "std");
        assert_eq!(role(&number(&["initial", "period_s"], 0.0).keys), "initial");
        assert_eq!(
            role(&number(&["controller", "f", "0", "1", "2"], 0.0).keys),
            "f"
        );
        assert!(!scenario_bound(&number(&["run", "duration_s"], 0.0)).contains(0.0));
        assert!(
            !scenario_bound(&number(&["expect", "settling_time_s_max", "x"], -1.0)).contains(-1.0)
        );
        assert!(scenario_bound(&number(&["initial", "theta"], -0.3)).contains(-0.3));
        assert!(!scenario_bound(&number(&["initial", "theta"], 1e308)).contains(1e308));
    }

    #[test]
    fn the_every_that_fits_keeps_the_estimate_inside_the_budget() {
        let m = MemoryEstimate {
            samples: 1e7,
            series: 20.0,
            plants: 2.0,
            per_step_values: 1.0,
            steps: 1e7,
            buffer_values: 1e3,
        };
        assert!(m.bytes() > MEMORY_BUDGET_BYTES);
        let every = m.every_that_fits().unwrap();
        let fitted = MemoryEstimate {
            samples: (m.steps / every).floor() + 2.0,
            ..m
        };
        assert!(fitted.bytes() <= MEMORY_BUDGET_BYTES, "{every}");
        let tighter = MemoryEstimate {
            samples: (m.steps / (every - 1.0)).floor() + 2.0,
            ..m
        };
        assert!(
            tighter.bytes() > MEMORY_BUDGET_BYTES,
            "{every} is the smallest"
        );
        // Values held per step alone beyond the budget: no `every` helps.
        let per_step = MemoryEstimate { steps: 1e8, ..m };
        assert_eq!(per_step.every_that_fits(), None);
    }
}
