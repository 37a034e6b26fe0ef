//! Controllers: sampled laws u = κ(t, x) that know nothing of the plant they drive.

pub mod computed_torque;
pub mod dob;
pub mod drive;
pub mod feedforward;
pub mod fuzzy_pd;
pub mod joint_pid;
pub mod lqr;
pub mod open_loop;
pub mod pdc;
pub mod pid;
pub mod reference;
pub mod sof_p_pi;
pub mod state_feedback;
pub mod swing_up;
pub mod ts_dob_pi;

use nalgebra::DVector;

/// A sampled controller; the loop calls it every `period_s` and holds its output (zero-order hold).
pub trait Controller: Send + Sync {
    /// Sample period, s.
    fn period_s(&self) -> f64;

    /// A short description for summaries (kind and gains).
    fn describe(&self) -> String;

    /// The control input for the state `x` measured at time `t_s`.
    fn update(&mut self, t_s: f64, x: &DVector<f64>) -> DVector<f64>;

    /// [`Self::update`] into `u` (the loop's entry point; overridden by laws that can compute
    /// without allocating).
    fn update_into(&mut self, t_s: f64, x: &DVector<f64>, u: &mut DVector<f64>) {
        u.copy_from(&self.update(t_s, x));
    }

    /// A fresh copy, so that each plant runs its own closed loop.
    fn clone_box(&self) -> Box<dyn Controller>;

    /// Per-rule state-feedback gains u = −Kᵢ z, for controllers that have them (for reports
    /// that check closed-loop poles).
    fn rule_gains(&self) -> Option<Vec<nalgebra::DMatrix<f64>>> {
        None
    }

    /// Internal signals of the last update worth recording (for example PDC rule weights),
    /// as (name, value); the names must not change during a run.
    fn signals(&self) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// The names of [`Self::signals`] (asked when a run starts recording them).
    fn signal_names(&self) -> Vec<String> {
        self.signals().into_iter().map(|(n, _)| n).collect()
    }

    /// The values of [`Self::signals`] in the order of [`Self::signal_names`], into a reused
    /// buffer (overridden by controllers with signals, so that recording allocates nothing).
    fn signal_values(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.signals().into_iter().map(|(_, v)| v));
    }
}
