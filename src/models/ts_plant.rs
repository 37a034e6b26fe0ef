//! A plant given as T-S matrices, without a URDF (the anti-disturbance T-S chapter, eqs. (17.1)–
//! (17.6)): rules
//! ẋ = (A_a + H F(t) E₁) x + (B_a + H F(t) E₂)(u + d₁) + d₂(t), y = C x, blended by memberships on
//! y, with the disturbance d₁ = Σⱼ gⱼ Vⱼ w of a T-S exosystem ẇ = Σⱼ gⱼ Wⱼ w (weights on one w
//! entry), F(t) = diag(sin ωt / 2, cos ωt / 2) and d₂(t) = a sin(ω₂ t).
//!
//! The time-varying terms come from harmonic "clock" states (s, c) with ṡ = ω c, ċ = −ω s, so the
//! model stays autonomous: the state is [x, w, s_F, c_F, s₂, c₂] (clocks start at (0, 1)).
//!
//! Reference: "Anti-disturbance Control for T-S Fuzzy Models Using Fuzzy Disturbance Modeling",
//! chapter 17 of a proceedings volume (the copy loopsim works from prints no authors or year; its
//! equations are numbered (17.1)–(17.19)).

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::fuzzy::membership::Memberships;

/// `[model.ts]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TsPlantSection {
    pub rules: Vec<TsRuleRows>,
    /// The output row C (y = C x), also the memberships' premise.
    pub c: Vec<f64>,
    pub memberships: Memberships,
    pub disturbance: TsDisturbanceSection,
    /// d₂(t) = amplitude · sin(omega_rad_s · t), one amplitude per state.
    pub d2: Option<Harmonic>,
    /// ΔA = H F(t) E₁, ΔB = H F(t) E₂ with F(t) = diag(sin ωt / 2, cos ωt / 2).
    pub uncertainty: Option<UncertaintySection>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TsRuleRows {
    pub a: Vec<Vec<f64>>,
    pub b: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TsDisturbanceSection {
    pub rules: Vec<crate::disturbance::ExoRule>,
    /// The w entry (0-based) the memberships are on.
    pub premise: usize,
    pub memberships: Memberships,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    pub amplitude: Vec<f64>,
    pub omega_rad_s: f64,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySection {
    pub h: Vec<Vec<f64>>,
    pub e1: Vec<Vec<f64>>,
    pub e2: Vec<f64>,
    pub omega_rad_s: f64,
}

/// H (n × 2), E₁ (2 × n), E₂ (2) and ω of ΔA = H F(t) E₁, ΔB = H F(t) E₂.
pub type Uncertainty = (DMatrix<f64>, DMatrix<f64>, DVector<f64>, f64);

/// The resolved plant.
#[derive(Clone, Debug)]
pub struct TsPlant {
    pub a: Vec<DMatrix<f64>>,
    pub b: Vec<DVector<f64>>,
    pub c: DMatrix<f64>,
    pub memberships: Memberships,
    pub w: Vec<DMatrix<f64>>,
    pub v: Vec<DMatrix<f64>>,
    pub premise: usize,
    pub w_memberships: Memberships,
    pub d2: Option<(DVector<f64>, f64)>,
    pub uncertainty: Option<Uncertainty>,
    layout: Layout,
}

fn matrix(rows: &[Vec<f64>]) -> Option<DMatrix<f64>> {
    let c = rows.first()?.len();
    (rows
        .iter()
        .all(|r| r.len() == c && r.iter().all(|v| v.is_finite())))
    .then(|| DMatrix::from_fn(rows.len(), c, |i, j| rows[i][j]))
}

impl TsPlant {
    /// Checks shapes and builds the plant; the error says what is wrong.
    pub fn from_section(s: &TsPlantSection) -> Result<Self, String> {
        let n = s.c.len();
        if n == 0 || s.rules.is_empty() || s.memberships.rules() != s.rules.len() {
            return Err("give a non-empty output row c and one membership per rule".into());
        }
        s.memberships.check()?;
        let mut a = Vec::new();
        let mut b = Vec::new();
        for (i, r) in s.rules.iter().enumerate() {
            let ai = matrix(&r.a).filter(|m| m.shape() == (n, n));
            if ai.is_none() || r.b.len() != n || r.b.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "rule {}: A must be {n}×{n} and b have {n} finite entries",
                    i + 1
                ));
            }
            a.push(ai.expect("checked"));
            b.push(DVector::from_column_slice(&r.b));
        }
        let d = &s.disturbance;
        let nw = d.rules.first().map_or(0, |r| r.v.len());
        if nw == 0 || d.memberships.rules() != d.rules.len() || d.premise >= nw {
            return Err("the disturbance needs rules with V of one length, one membership per rule and a premise index into w".into());
        }
        d.memberships.check()?;
        let mut w = Vec::new();
        let mut v = Vec::new();
        for r in &d.rules {
            let (wm, vm, _) = crate::disturbance::exosystem_matrices(&r.w, &r.v, &vec![0.0; nw])?;
            w.push(wm);
            v.push(vm);
        }
        let d2 = match &s.d2 {
            Some(h) if h.amplitude.len() == n && h.omega_rad_s.is_finite() => {
                Some((DVector::from_column_slice(&h.amplitude), h.omega_rad_s))
            }
            Some(_) => return Err(format!("d2 needs {n} amplitudes and a finite omega_rad_s")),
            None => None,
        };
        let uncertainty = match &s.uncertainty {
            Some(u) => {
                let h = matrix(&u.h).filter(|m| m.shape() == (n, 2));
                let e1 = matrix(&u.e1).filter(|m| m.shape() == (2, n));
                match (h, e1) {
                    (Some(h), Some(e1)) if u.e2.len() == 2 && u.omega_rad_s.is_finite() => {
                        Some((h, e1, DVector::from_column_slice(&u.e2), u.omega_rad_s))
                    }
                    _ => return Err(format!("uncertainty needs H {n}×2, E1 2×{n}, e2 with 2 entries and a finite omega_rad_s")),
                }
            }
            None => None,
        };
        // No URDF: each state names itself as its joint.
        let sv = |name: String, unit| StateVar::new(&name, &name, Quantity::Position, unit);
        let mut states: Vec<StateVar> = (1..=n).map(|i| sv(format!("x{i}"), "1")).collect();
        states.extend((1..=nw).map(|i| sv(format!("w{i}"), "1")));
        if uncertainty.is_some() {
            states.push(sv("clock_f_sin".into(), "1"));
            states.push(sv("clock_f_cos".into(), "1"));
        }
        if d2.is_some() {
            states.push(sv("clock_d2_sin".into(), "1"));
            states.push(sv("clock_d2_cos".into(), "1"));
        }
        let layout = Layout {
            states,
            inputs: vec![InputVar {
                name: "u".into(),
                joints: vec![],
                unit: "1",
                limit: f64::INFINITY,
                thruster: None,
            }],
        };
        Ok(Self {
            a,
            b,
            c: DMatrix::from_row_slice(1, n, &s.c),
            memberships: s.memberships.clone(),
            w,
            v,
            premise: d.premise,
            w_memberships: d.memberships.clone(),
            d2,
            uncertainty,
            layout,
        })
    }

    pub fn n(&self) -> usize {
        self.c.ncols()
    }

    pub fn nw(&self) -> usize {
        self.w[0].nrows()
    }

    /// The disturbance d₁ = Σ gⱼ Vⱼ w and the exosystem field Σ gⱼ Wⱼ w.
    pub fn exosystem(&self, w: &DVector<f64>) -> (f64, DVector<f64>) {
        let g = self.w_memberships.weights(w[self.premise]);
        self.w
            .iter()
            .zip(&self.v)
            .zip(g)
            .fold((0.0, DVector::zeros(w.len())), |(d, f), ((wm, vm), g)| {
                (d + (vm * w)[0] * g, f + wm * w * g)
            })
    }

    /// The blended rule matrices at output y: Σ h_a A_a, Σ h_a B_a.
    pub fn blended(&self, y: f64) -> (DMatrix<f64>, DVector<f64>) {
        let h = self.memberships.weights(y);
        let n = self.n();
        self.a.iter().zip(&self.b).zip(h).fold(
            (DMatrix::zeros(n, n), DVector::zeros(n)),
            |(a, b), ((ai, bi), h)| (a + ai * h, b + bi * h),
        )
    }
}

impl Model for TsPlant {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn default_state(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.layout.states.len());
        for (i, s) in self.layout.states.iter().enumerate() {
            if s.name.ends_with("_cos") {
                x[i] = 1.0;
            }
        }
        x
    }

    /// The output y = C x and the disturbance d₁ (the controller's estimate is its own signal).
    fn signals(&self, z: &DVector<f64>) -> Vec<(String, f64)> {
        let (n, nw) = (self.n(), self.nw());
        let (d1, _) = self.exosystem(&z.rows(n, nw).into_owned());
        vec![("y".into(), (&self.c * z.rows(0, n))[0]), ("d1".into(), d1)]
    }

    fn derivative_forced(&self, z: &DVector<f64>, u: &DVector<f64>, _q: &[f64]) -> DVector<f64> {
        let (n, nw) = (self.n(), self.nw());
        let x = z.rows(0, n).into_owned();
        let w = z.rows(n, nw).into_owned();
        let y = (&self.c * &x)[0];
        let (mut a, mut b) = self.blended(y);
        let (d1, dw) = self.exosystem(&w);
        let mut out = DVector::zeros(z.len());
        let mut k = n + nw;
        if let Some((h, e1, e2, om)) = &self.uncertainty {
            let (s, c) = (z[k], z[k + 1]);
            let f = DMatrix::from_diagonal(&DVector::from_vec(vec![s / 2.0, c / 2.0]));
            a += h * &f * e1;
            b += h * &f * e2;
            out[k] = om * c;
            out[k + 1] = -om * s;
            k += 2;
        }
        let mut dx = &a * &x + &b * (u[0] + d1);
        if let Some((amp, om)) = &self.d2 {
            let (s, c) = (z[k], z[k + 1]);
            dx += amp * s;
            out[k] = om * c;
            out[k + 1] = -om * s;
        }
        out.rows_mut(0, n).copy_from(&dx);
        out.rows_mut(n, nw).copy_from(&dw);
        out
    }
}
