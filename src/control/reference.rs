//! Reference signals r(t) for tracking controllers.

use serde::Deserialize;

/// A position command as a scenario writes it (rad).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Reference {
    /// `value` from `start_s` on (0 before).
    Step { value: f64, start_s: f64 },
    /// A rectangular command between 0 and `value`, `value` for the first half of each period.
    Square { value: f64, period_s: f64 },
}

impl Reference {
    pub fn at(&self, t_s: f64) -> f64 {
        match self {
            Reference::Step { value, start_s } => {
                if t_s >= *start_s {
                    *value
                } else {
                    0.0
                }
            }
            Reference::Square { value, period_s } => {
                if (t_s / period_s).fract() < 0.5 {
                    *value
                } else {
                    0.0
                }
            }
        }
    }

    /// Checks the numbers; returns what is wrong.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Reference::Step { value, start_s } if value.is_finite() && start_s.is_finite() => {
                Ok(())
            }
            Reference::Square { value, period_s }
                if value.is_finite() && period_s.is_finite() && *period_s > 0.0 =>
            {
                Ok(())
            }
            _ => Err("the reference needs finite numbers and a positive period".into()),
        }
    }
}
