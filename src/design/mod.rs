//! Design specs for `loopsim synth`: a design problem in TOML (matrices, or a scenario's model
//! linearised at operating points), solved by the synthesis layer, reported, and saved as a gains
//! file that a scenario's `state_feedback` controller reads.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use crate::error::{Error, Location, Result};
use crate::gains::{matrix_to_rows, GainsFile, Rows};
use crate::models::{discretize_euler, discretize_zoh, linearize};
use crate::scenario::{normalize, Scenario};
use crate::synth::estimation::{kalman_continuous, kalman_discrete, observer_gain};
use crate::synth::feedback::{
    lqr_by_lmi, state_feedback, FeedbackDesign, FeedbackSpec, Scheme, StateSpace, Time,
};
use crate::synth::lmi::LmiError;
use crate::synth::regions::Region;
use crate::synth::riccati::{care, dare};

mod ilmi;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    pub system: SystemSection,
    pub design: DesignSection,
    #[serde(default)]
    pub output: OutputSection,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TimeName {
    Continuous,
    Discrete,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    #[default]
    Zoh,
    Euler,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSection {
    pub time: TimeName,
    /// Sample period (discrete designs from a scenario's model), s.
    pub period_s: Option<f64>,
    #[serde(default)]
    pub discretization: Discretization,
    /// The systems as matrices: one, or several (vertices, T-S rules).
    #[serde(default)]
    pub models: Vec<ModelMatrices>,
    /// Or: the model of this scenario (relative to the spec), linearised at each operating point.
    pub scenario: Option<PathBuf>,
    /// Or: the generic rigid-body model of this URDF (relative to the spec), linearised exactly
    /// at each operating point (state names: the joints and `<joint>_dot`).
    pub urdf: Option<PathBuf>,
    /// With `urdf`: gravitational acceleration along −z, m/s² (default 9.81).
    pub gravity_m_s2: Option<f64>,
    #[serde(default)]
    pub operating_points: Vec<BTreeMap<String, f64>>,
    /// With `scenario`: B₁ is the channel of a generalized force on this joint (N or N·m), from
    /// the model's linearisation, discretised with B₂ (so a held disturbance matches a held input).
    pub disturbance_joint: Option<String>,
    /// Disturbance input, performance output and measured output, shared by all models.
    pub b1: Option<Rows>,
    pub c1: Option<Rows>,
    pub d11: Option<Rows>,
    pub d12: Option<Rows>,
    pub c: Option<Rows>,
    /// ILMI: the delayed-state matrix A_d of x⁺ = A x + A_d (x(k − τ) − x), shared by all rules
    /// (the paper's σ(k) split: A_d(1,1) = 1 − ρ).
    pub state_delay: Option<Rows>,
    /// ILMI: the norm-bounded perturbation ΔA = D Δ Q₁, ΔB = D Δ Q₃ with ‖Δ‖ ≤ 1.
    pub perturbation_d: Option<Rows>,
    pub perturbation_q1: Option<Rows>,
    pub perturbation_q3: Option<Rows>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMatrices {
    pub a: Rows,
    pub b2: Rows,
    /// The rule's affine term aᵢ (ILMI designs of affine T-S models).
    pub affine: Option<Vec<f64>>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    Lqr,
    LqrLmi,
    Stabilize,
    Hinf,
    H2,
    H2hinf,
    Kalman,
    Observer,
    Ilmi,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum SchemeName {
    #[default]
    Common,
    Pdc,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RegionSpec {
    HalfPlane { max_real: f64 },
    Disk { center: f64, radius: f64 },
    Sector { half_angle_deg: f64 },
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSection {
    pub method: Method,
    #[serde(default)]
    pub scheme: SchemeName,
    pub q_diag: Option<Vec<f64>>,
    pub r_diag: Option<Vec<f64>>,
    pub qw_diag: Option<Vec<f64>>,
    pub rv_diag: Option<Vec<f64>>,
    #[serde(default)]
    pub regions: Vec<RegionSpec>,
    pub hinf_weight: Option<f64>,
    pub h2_weight: Option<f64>,
    pub suboptimality: Option<f64>,
    /// ILMI: the attenuation γ of Σ xᵀS x < γ² Σ vᵀv (eq. (9)) and the weight S's diagonal.
    pub gamma: Option<f64>,
    pub s_diag: Option<Vec<f64>>,
    /// ILMI: or a full symmetric positive definite S.
    pub s: Option<Rows>,
    /// ILMI: the state the memberships are on, and the rules that carry their affine term on a
    /// premise interval (the paper's eqs. (19)–(20)).
    pub premise: Option<String>,
    #[serde(default)]
    pub affine_intervals: Vec<ilmi::AffineInterval>,
    /// ILMI: which rule pairs can be active together (default: neighbours).
    #[serde(default)]
    pub pairs: ilmi::PairsName,
    pub max_iterations: Option<usize>,
    /// ILMI: start from these gains (a gains file, relative to the spec) instead of a
    /// delay-independent PDC design; with `keep_gains` only check them against Theorem 1.
    pub initial_gains: Option<PathBuf>,
    #[serde(default)]
    pub keep_gains: bool,
    /// ILMI: after the first certified point, keep iterating to lower γ.
    #[serde(default)]
    pub minimize_gamma: bool,
}

#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Where to write the gains (relative to the spec file).
    pub gains: Option<PathBuf>,
}

/// A design problem read from disk.
pub struct Spec {
    pub path: PathBuf,
    pub source: String,
    pub file: SpecFile,
}

/// What `synth` computed, ready to print and save.
#[derive(Clone, Debug)]
pub struct DesignReport {
    pub method: Method,
    /// u = −K x gains (state feedback) or observer/Kalman gains L.
    pub gains: Vec<DMatrix<f64>>,
    /// Closed-loop (or estimator-error) poles per model.
    pub poles: Vec<Vec<(f64, f64)>>,
    /// The LMI design record (γ, H2 bounds, achieved norms), for LMI state-feedback methods.
    pub feedback: Option<FeedbackDesign>,
    /// The certificate: smallest eigenvalue of each signed LMI, or the Riccati residual.
    pub certificate: String,
    /// The ILMI record (steps, P, ξ, least γ), for `method = "ilmi"`.
    pub ilmi: Option<crate::synth::ilmi::IlmiDesign>,
}

impl Spec {
    pub fn load(path: &Path) -> Result<Self> {
        let source = std::fs::read_to_string(path)
            .map_err(|e| Error::io("cannot read design spec", path, e))?;
        let file = crate::tomlfile::parse(path, &source)?;
        Ok(Self {
            path: path.to_path_buf(),
            source,
            file,
        })
    }

    fn locate(&self, keys: &[&str]) -> Location {
        crate::tomlfile::locate(&self.path, &self.source, keys)
    }

    fn matrix(&self, rows: &Rows, keys: &[&str]) -> Result<DMatrix<f64>> {
        let m = crate::gains::rows_to_matrix(rows).ok_or_else(|| {
            Error::input(
                self.locate(keys),
                format!(
                    "`{}` has rows of different lengths",
                    keys.last().unwrap_or(&"")
                ),
                "give a rectangular matrix as a list of equally long rows",
            )
        })?;
        if m.iter().any(|v| !v.is_finite()) {
            return Err(Error::input(
                self.locate(keys),
                format!("`{}` holds a non-finite entry", keys.last().unwrap_or(&"")),
                "give finite numbers",
            ));
        }
        Ok(m)
    }

    fn shape_error(&self, keys: &[&str], got: (usize, usize), want: String) -> Error {
        Error::input(
            self.locate(keys),
            format!("`{}` is {}×{}; {want}", keys.join("."), got.0, got.1),
            "fix the matrix's size to match the system's dimensions",
        )
    }

    fn time(&self) -> Time {
        match self.file.system.time {
            TimeName::Continuous => Time::Continuous,
            TimeName::Discrete => Time::Discrete,
        }
    }

    /// The systems of the spec with their shapes checked (each wrong key named).
    pub fn systems(&self) -> Result<Vec<StateSpace>> {
        Ok(self.systems_affine()?.0)
    }

    /// The systems and their affine terms aᵢ (a model's f(xᵢ) − Aᵢxᵢ at each operating point,
    /// discretised like B₂; a matrix model's `affine`, zero if absent).
    pub fn systems_affine(&self) -> Result<(Vec<StateSpace>, Vec<DVector<f64>>)> {
        let sys = &self.file.system;
        let mut base: Vec<(DMatrix<f64>, DMatrix<f64>)> = Vec::new();
        let mut affine: Vec<DVector<f64>> = Vec::new();
        // Per-model disturbance channels (from `disturbance_joint`).
        let mut model_b1: Vec<DMatrix<f64>> = Vec::new();
        let given = [
            sys.scenario.is_some(),
            sys.urdf.is_some(),
            !sys.models.is_empty(),
        ];
        match given.iter().filter(|g| **g).count() {
            0 => {
                return Err(Error::input(
                    self.locate(&["system"]),
                    "no system: give [[system.models]] with `a` and `b2`, a `scenario` or a `urdf`",
                    "see docs/synthesis.md, section \"The design spec\"",
                ))
            }
            1 => {}
            _ => {
                return Err(Error::input(
                    self.locate(&["system"]),
                    "more than one of `scenario`, `urdf` and `models` is given",
                    "describe the system by matrices, by a scenario's model or by a URDF",
                ))
            }
        }
        if sys.models.is_empty() {
            let model = self.system_model()?;
            self.model_systems(model.as_ref(), &mut base, &mut affine, &mut model_b1)?;
        } else {
            self.matrix_models(&mut base, &mut affine)?;
        }
        let systems = self.with_performance(base, &model_b1)?;
        Ok((systems, affine))
    }

    /// The `[[system.models]]` matrices (A, B₂, affine term), each shape checked.
    fn matrix_models(
        &self,
        base: &mut Vec<(DMatrix<f64>, DMatrix<f64>)>,
        affine: &mut Vec<DVector<f64>>,
    ) -> Result<()> {
        let sys = &self.file.system;
        for (i, m) in sys.models.iter().enumerate() {
            let idx = i.to_string();
            let a = self.matrix(&m.a, &["system", "models", &idx, "a"])?;
            if a.nrows() != a.ncols() || a.nrows() == 0 {
                return Err(self.shape_error(
                    &["system", "models", &idx, "a"],
                    a.shape(),
                    "A must be square and non-empty".into(),
                ));
            }
            let b = self.matrix(&m.b2, &["system", "models", &idx, "b2"])?;
            if b.nrows() != a.nrows() || b.ncols() == 0 {
                return Err(self.shape_error(
                    &["system", "models", &idx, "b2"],
                    b.shape(),
                    format!(
                        "B₂ needs {} rows (A is {}×{}) and at least one column",
                        a.nrows(),
                        a.nrows(),
                        a.ncols()
                    ),
                ));
            }
            let offset = match &m.affine {
                Some(v) if v.len() == a.nrows() && v.iter().all(|x| x.is_finite()) => {
                    DVector::from_column_slice(v)
                }
                Some(v) => {
                    return Err(Error::input(
                        self.locate(&["system", "models", &idx, "affine"]),
                        format!(
                            "`affine` has {} entries; A has {} states",
                            v.len(),
                            a.nrows()
                        ),
                        "give one finite number per state",
                    ))
                }
                None => DVector::zeros(a.nrows()),
            };
            affine.push(offset);
            base.push((a, b));
        }
        Ok(())
    }

    /// A floating base's operating point completed (upright unless its quaternion is given,
    /// which must be unit) and the inputs that hold it there ([`crate::models::tangent::trim`]),
    /// errors located at `at`.
    fn floating_trim(
        &self,
        model: &dyn crate::models::Model,
        chart: &crate::models::tangent::BaseChart,
        x: &mut DVector<f64>,
        point: &BTreeMap<String, f64>,
        at: &[&str],
    ) -> Result<DVector<f64>> {
        let quaternion = ["base_qw", "base_qx", "base_qy", "base_qz"];
        let given = quaternion.iter().any(|k| point.contains_key(*k));
        chart.complete_orientation(x, given).map_err(|norm| {
            Error::input(
                self.locate(at),
                format!("the base's quaternion (base_qw, base_qx, base_qy, base_qz) has norm {norm}, not 1"),
                "give a unit quaternion, or leave the four out for the upright base",
            )
        })?;
        crate::models::tangent::trim(model, x).map_err(|residual| {
            Error::input(
                self.locate(at),
                format!("the inputs cannot hold the floating base at rest here: the best of them leave accelerations of {residual:.3e} (SI units /s)"),
                "a floating base is designed about an equilibrium: give inputs that can carry its weight (e.g. [model] thrusters), or an operating point where the floor does",
            )
        })
    }

    /// The model `scenario` or `urdf` names (relative to the spec).
    fn system_model(&self) -> Result<std::sync::Arc<dyn crate::models::Model>> {
        let sys = &self.file.system;
        let dir = self.path.parent().unwrap_or(Path::new("."));
        if let Some(urdf) = &sys.urdf {
            let g = sys.gravity_m_s2.unwrap_or(9.81);
            if !(g.is_finite() && g >= 0.0) {
                return Err(Error::input(
                    self.locate(&["system", "gravity_m_s2"]),
                    format!("gravity_m_s2 = {g} must be a finite, non-negative acceleration"),
                    "9.81 on Earth; 0 for a horizontal mechanism",
                ));
            }
            let robot = crate::robot::RobotDescription::load(&normalize(&dir.join(urdf)))
                .map_err(|e| crate::context::named_at(e, self.locate(&["system", "urdf"])))?;
            return Ok(std::sync::Arc::new(
                crate::models::rigid::RigidModel::from_urdf(&robot, g)?,
            ));
        }
        let scenario = sys.scenario.as_ref().expect("checked: one system source");
        let scenario = Scenario::load(&normalize(&dir.join(scenario)))?;
        Ok(scenario.build()?.model)
    }

    /// The model linearised at each operating point (u = 0), with the affine term and the
    /// `disturbance_joint` channel as extra input columns, discretised with B₂.
    fn model_systems(
        &self,
        model: &dyn crate::models::Model,
        base: &mut Vec<(DMatrix<f64>, DMatrix<f64>)>,
        affine: &mut Vec<DVector<f64>>,
        model_b1: &mut Vec<DMatrix<f64>>,
    ) -> Result<()> {
        let sys = &self.file.system;
        let names = model.layout().state_names();
        let chart = model.layout().base_chart();
        let points = if sys.operating_points.is_empty() {
            vec![BTreeMap::new()]
        } else {
            sys.operating_points.clone()
        };
        for (i, point) in points.iter().enumerate() {
            let mut x = DVector::zeros(names.len());
            for (name, v) in point {
                let Some(k) = names.iter().position(|n| n == name) else {
                    return Err(Error::input(
                        self.locate(&["system", "operating_points", &i.to_string()]),
                        format!("unknown state `{name}`"),
                        format!("the model's states are: {}", names.join(", ")),
                    ));
                };
                x[k] = *v;
            }
            let at = ["system", "operating_points", &i.to_string()];
            // A floating base: on the reduced state about its trim (crate::models::tangent), u
            // the deviation from the trim and the affine term the reduced flow there (≈ 0).
            let (a, mut b, c, p) = match &chart {
                None => {
                    let u0 = DVector::zeros(model.input_dim());
                    let (a, b) = linearize(model, &x, &u0);
                    // The affine term rides as the last input column, discretised with B₂.
                    let c = model.derivative(&x, &u0) - &a * &x;
                    (a, b, c, None)
                }
                Some(chart) => {
                    let u0 = self.floating_trim(model, chart, &mut x, point, &at)?;
                    let (a, b) = crate::models::tangent::linearize_tangent(model, &x, &u0);
                    let (p, _) = chart.projections(&x);
                    let c = &p * model.derivative(&x, &u0);
                    (a, b, c, Some(p))
                }
            };
            // The disturbance channel's column (f is affine in u and q: any u gives it).
            let u0 = DVector::zeros(model.input_dim());
            let m = b.ncols();
            if let Some(joint) = &sys.disturbance_joint {
                let joints = model.layout().joints();
                let j = joints.iter().position(|n| n == joint).ok_or_else(|| {
                    Error::input(
                        self.locate(&["system", "disturbance_joint"]),
                        format!("the model has no joint `{joint}`"),
                        format!("its joints are: {}", joints.join(", ")),
                    )
                })?;
                // ∂f/∂qⱼ by central differences (f is affine in q; h = 1 is exact up to rounding).
                let q = |v: f64| {
                    let mut q = vec![0.0; joints.len()];
                    q[j] = v;
                    model.derivative_forced(&x, &u0, &q)
                };
                let column = (q(1.0) - q(-1.0)) / 2.0;
                b = b.insert_column(m, 0.0);
                b.set_column(
                    m,
                    &p.as_ref().map_or_else(|| column.clone(), |p| p * &column),
                );
            }
            let last = b.ncols();
            b = b.insert_column(last, 0.0);
            b.set_column(last, &c);
            let (ad, bd) = match sys.time {
                TimeName::Continuous => (a, b),
                TimeName::Discrete => {
                    let t = sys
                        .period_s
                        .filter(|t| t.is_finite() && *t > 0.0)
                        .ok_or_else(|| {
                            Error::input(
                                self.locate(&["system"]),
                                "a discrete design from a model needs a positive `period_s`",
                                "add period_s = the controller's sample period in seconds",
                            )
                        })?;
                    match sys.discretization {
                        Discretization::Zoh => discretize_zoh(&a, &b, t),
                        Discretization::Euler => discretize_euler(&a, &b, t),
                    }
                }
            };
            if sys.disturbance_joint.is_some() {
                model_b1.push(bd.columns(m, 1).into_owned());
            }
            affine.push(bd.column(last).into_owned());
            base.push((ad, bd.columns(0, m).into_owned()));
        }
        Ok(())
    }

    /// The systems from the models' (A, B₂) with the performance channels B₁, C₁, D₁₁, D₁₂ (a
    /// model's own B₁ from `disturbance_joint` first), every shape checked.
    fn with_performance(
        &self,
        base: Vec<(DMatrix<f64>, DMatrix<f64>)>,
        model_b1: &[DMatrix<f64>],
    ) -> Result<Vec<StateSpace>> {
        let sys = &self.file.system;
        let (n, m) = (base[0].0.nrows(), base[0].1.ncols());
        for (i, (a, b)) in base.iter().enumerate() {
            if a.nrows() != n || b.ncols() != m {
                return Err(self.shape_error(
                    &["system", "models", &i.to_string(), "a"],
                    a.shape(),
                    format!("model 1 has {n} states and {m} inputs; all models must match"),
                ));
            }
        }
        let opt = |rows: &Option<Rows>, key: &str| -> Result<Option<DMatrix<f64>>> {
            rows.as_ref()
                .map(|r| self.matrix(r, &["system", key]))
                .transpose()
        };
        let b1 = opt(&sys.b1, "b1")?;
        if b1.is_some() && !model_b1.is_empty() {
            return Err(Error::input(
                self.locate(&["system", "b1"]),
                "both `b1` and `disturbance_joint` are given",
                "give the disturbance channel one way",
            ));
        }
        let b1 = b1.or_else(|| model_b1.first().cloned());
        let c1 = opt(&sys.c1, "c1")?;
        let nw = b1.as_ref().map_or(0, |b| b.ncols());
        let nz = c1.as_ref().map_or(0, |c| c.nrows());
        if let Some(b1) = &b1 {
            if b1.nrows() != n {
                return Err(self.shape_error(
                    &["system", "b1"],
                    b1.shape(),
                    format!("B₁ needs {n} rows"),
                ));
            }
        }
        if let Some(c1) = &c1 {
            if c1.ncols() != n {
                return Err(self.shape_error(
                    &["system", "c1"],
                    c1.shape(),
                    format!("C₁ needs {n} columns"),
                ));
            }
        }
        let d11 = opt(&sys.d11, "d11")?.unwrap_or_else(|| DMatrix::zeros(nz, nw));
        if d11.shape() != (nz, nw) {
            return Err(self.shape_error(
                &["system", "d11"],
                d11.shape(),
                format!("D₁₁ must be {nz}×{nw} (rows of C₁ × columns of B₁)"),
            ));
        }
        let d12 = opt(&sys.d12, "d12")?.unwrap_or_else(|| DMatrix::zeros(nz, m));
        if d12.shape() != (nz, m) {
            return Err(self.shape_error(
                &["system", "d12"],
                d12.shape(),
                format!("D₁₂ must be {nz}×{m} (rows of C₁ × inputs)"),
            ));
        }
        Ok(base
            .into_iter()
            .enumerate()
            .map(|(i, (a, b))| {
                let b1 = model_b1.get(i).cloned().or_else(|| b1.clone());
                StateSpace::new(a, b).with_performance(
                    b1.unwrap_or_else(|| DMatrix::zeros(n, 0)),
                    c1.clone().unwrap_or_else(|| DMatrix::zeros(0, n)),
                    d11.clone(),
                    d12.clone(),
                )
            })
            .collect())
    }

    fn weights(
        &self,
        w: &Option<Vec<f64>>,
        key: &str,
        len: usize,
        strict: bool,
    ) -> Result<DMatrix<f64>> {
        let w = w.as_ref().ok_or_else(|| {
            Error::input(
                self.locate(&["design"]),
                format!("the method needs `{key}`"),
                format!("add {key} = [...] with {len} entries"),
            )
        })?;
        if w.len() != len
            || !w
                .iter()
                .all(|v| v.is_finite() && if strict { *v > 0.0 } else { *v >= 0.0 })
        {
            return Err(Error::input(
                self.locate(&["design", key]),
                format!(
                    "`{key}` = {w:?} must have {len} {} entries",
                    if strict { "positive" } else { "non-negative" }
                ),
                "one weight per state or input",
            ));
        }
        Ok(DMatrix::from_diagonal(&DVector::from_column_slice(w)))
    }

    fn measured(&self, n: usize) -> Result<DMatrix<f64>> {
        let rows = self.file.system.c.as_ref().ok_or_else(|| {
            Error::input(
                self.locate(&["system"]),
                "the method needs the measured output `c`",
                "add c = [[...]] to [system]",
            )
        })?;
        let c = self.matrix(rows, &["system", "c"])?;
        if c.ncols() != n {
            return Err(self.shape_error(
                &["system", "c"],
                c.shape(),
                format!("C needs {n} columns"),
            ));
        }
        Ok(c)
    }

    /// Solves the design problem.
    pub fn solve(&self) -> Result<DesignReport> {
        let systems = self.systems()?;
        let d = &self.file.design;
        let time = self.time();
        let (n, m) = (systems[0].n(), systems[0].b2.ncols());
        let single = |what: &str| -> Result<&StateSpace> {
            if systems.len() == 1 {
                Ok(&systems[0])
            } else {
                Err(Error::input(
                    self.locate(&["system"]),
                    format!(
                        "{what} designs one system; the spec gives {}",
                        systems.len()
                    ),
                    "give one model (or use a multi-model method: stabilize, hinf, h2, h2hinf)",
                ))
            }
        };
        let mut report = DesignReport {
            method: d.method,
            gains: vec![],
            poles: vec![],
            feedback: None,
            certificate: String::new(),
            ilmi: None,
        };
        match d.method {
            Method::Lqr | Method::LqrLmi => {
                let s = single("LQR")?;
                let q = self.weights(&d.q_diag, "q_diag", n, false)?;
                let r = self.weights(&d.r_diag, "r_diag", m, true)?;
                let k = match (d.method, time) {
                    (Method::Lqr, Time::Continuous) | (Method::Lqr, Time::Discrete) => {
                        let sol = if time == Time::Continuous {
                            care(&s.a, &s.b2, &q, &r)?
                        } else {
                            dare(&s.a, &s.b2, &q, &r)?
                        };
                        report.certificate =
                            format!("Riccati relative residual {:.2e}", sol.relative_residual);
                        sol.k
                    }
                    (_, Time::Continuous) => {
                        report.certificate =
                            "LMI (Riccati inequality) checked at the solution".into();
                        lqr_by_lmi(&s.a, &s.b2, &q, &r).map_err(lmi_error)?
                    }
                    (_, Time::Discrete) => {
                        return Err(Error::input(
                            self.locate(&["design", "method"]),
                            "lqr_lmi is continuous-time only",
                            "use method = \"lqr\" for discrete designs",
                        ))
                    }
                };
                report.poles.push(poles_of(&(&s.a - &s.b2 * &k)));
                report.gains.push(k);
            }
            Method::Kalman => {
                let s = single("a Kalman filter")?;
                let c = self.measured(n)?;
                let qw = self.weights(&d.qw_diag, "qw_diag", n, false)?;
                let rv = self.weights(&d.rv_diag, "rv_diag", c.nrows(), true)?;
                let k = if time == Time::Continuous {
                    kalman_continuous(&s.a, &c, &qw, &rv)?
                } else {
                    kalman_discrete(&s.a, &c, &qw, &rv)?
                };
                report.certificate =
                    format!("Riccati relative residual {:.2e}", k.relative_residual);
                let err = if time == Time::Continuous {
                    &s.a - &k.l * &c
                } else {
                    &s.a - &s.a * &k.l * &c
                };
                report.poles.push(poles_of(&err));
                report.gains.push(k.l);
            }
            Method::Observer => {
                let s = single("an observer")?;
                let c = self.measured(n)?;
                let l = observer_gain(&s.a, &c, time, &self.feedback_spec()?).map_err(lmi_error)?;
                report.certificate = "LMIs checked at the solution".into();
                report.poles.push(poles_of(&(&s.a - &l * &c)));
                report.gains.push(l);
            }
            Method::Stabilize | Method::Hinf | Method::H2 | Method::H2hinf => {
                solve_state_feedback(&systems, &self.feedback_spec()?, &mut report)?;
            }
            Method::Ilmi => self.solve_ilmi(&mut report)?,
        }
        Ok(report)
    }

    fn feedback_spec(&self) -> Result<FeedbackSpec> {
        let d = &self.file.design;
        let mut spec = FeedbackSpec::stabilize(self.time());
        spec.scheme = match d.scheme {
            SchemeName::Common => Scheme::Common,
            SchemeName::Pdc => Scheme::Pdc,
        };
        for (i, r) in d.regions.iter().enumerate() {
            let at = self.locate(&["design", "regions", &i.to_string()]);
            spec.regions.push(match r {
                RegionSpec::HalfPlane { max_real } => Region::HalfPlane {
                    max_real: *max_real,
                },
                RegionSpec::Disk { center, radius } if *radius > 0.0 => Region::Disk {
                    center: *center,
                    radius: *radius,
                },
                RegionSpec::Disk { .. } => {
                    return Err(Error::input(
                        at,
                        "a disk region needs a positive radius",
                        "set radius > 0",
                    ))
                }
                RegionSpec::Sector { half_angle_deg }
                    if *half_angle_deg > 0.0 && *half_angle_deg < 90.0 =>
                {
                    Region::Sector {
                        half_angle_rad: half_angle_deg.to_radians(),
                    }
                }
                RegionSpec::Sector { .. } => {
                    return Err(Error::input(
                        at,
                        "a sector's half angle must lie in (0°, 90°)",
                        "half_angle_deg = 60 gives a damping ratio of at least 0.5",
                    ))
                }
            });
        }
        let (hinf, h2) = match d.method {
            Method::Hinf => (Some(d.hinf_weight.unwrap_or(1.0)), None),
            Method::H2 => (None, Some(d.h2_weight.unwrap_or(1.0))),
            Method::H2hinf => (
                Some(d.hinf_weight.unwrap_or(1.0)),
                Some(d.h2_weight.unwrap_or(1.0)),
            ),
            _ => (None, None),
        };
        spec.hinf_weight = hinf;
        spec.h2_weight = h2;
        if let Some(s) = d.suboptimality {
            if !(s.is_finite() && s >= 0.0) {
                return Err(Error::input(
                    self.locate(&["design", "suboptimality"]),
                    "suboptimality must be a non-negative number",
                    "0.01 accepts 1 % above the optimal objective",
                ));
            }
            spec.suboptimality = s;
        }
        Ok(spec)
    }

    /// Where the gains go, resolved relative to the spec.
    pub fn gains_path(&self) -> Option<PathBuf> {
        self.file
            .output
            .gains
            .as_ref()
            .map(|g| normalize(&self.path.parent().unwrap_or(Path::new(".")).join(g)))
    }
}

/// A synthesis failure as a design error with its help line.
fn lmi_error(e: LmiError) -> Error {
    Error::Design {
        message: e.to_string(),
        help: Some(hint(&e).into()),
    }
}

/// The eigenvalues of `a` as (re, im) pairs.
fn poles_of(a: &DMatrix<f64>) -> Vec<(f64, f64)> {
    a.clone()
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect()
}

/// The LMI state-feedback methods (stabilize, hinf, h2, h2hinf): gains, closed-loop poles per
/// system and the certificate (the strict LMIs' smallest eigenvalue) into `report`.
fn solve_state_feedback(
    systems: &[StateSpace],
    spec: &FeedbackSpec,
    report: &mut DesignReport,
) -> Result<()> {
    let design = state_feedback(systems, spec).map_err(lmi_error)?;
    let strict = design.lmi_margins.iter().filter(|m| m.strict);
    let min = strict
        .clone()
        .map(|m| m.min_eigenvalue)
        .fold(f64::INFINITY, f64::min);
    report.certificate = format!(
        "{} LMIs checked at the solution; the {} strict ones hold with smallest eigenvalue {min:.2e} (solver {})",
        design.lmi_margins.len(),
        strict.count(),
        design.solver_status
    );
    for (i, s) in systems.iter().enumerate() {
        let k = &design.gains[if design.gains.len() == 1 { 0 } else { i }];
        report.poles.push(poles_of(&(&s.a - &s.b2 * k)));
    }
    report.gains = design.gains.clone();
    report.feedback = Some(design);
    Ok(())
}

fn hint(e: &LmiError) -> &'static str {
    match e {
        LmiError::Infeasible { .. } => "no gain meets all the constraints: relax the pole regions, check stabilisability, or use PDC for T-S rules",
        LmiError::Unbounded { .. } => "the objective is unbounded: check the performance channels B₁, C₁, D₁₂",
        LmiError::Numerical { .. } | LmiError::CheckFailed { .. } => "the problem is badly scaled: rescale states or inputs, or loosen the regions",
        LmiError::Malformed { .. } => "check the matrices' shapes",
    }
}

impl DesignReport {
    /// The human-readable report `loopsim synth` prints.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let fmt_m = |m: &DMatrix<f64>| -> String {
            (0..m.nrows())
                .map(|i| {
                    format!(
                        "[{}]",
                        m.row(i)
                            .iter()
                            .map(|v| format!("{v:.6}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let label = match self.method {
            Method::Kalman | Method::Observer => "L",
            _ => "K (u = −K x)",
        };
        for (i, k) in self.gains.iter().enumerate() {
            let _ = writeln!(
                s,
                "{label}{} = {}",
                if self.gains.len() > 1 {
                    format!(" rule {}", i + 1)
                } else {
                    String::new()
                },
                fmt_m(k)
            );
        }
        for (i, p) in self.poles.iter().enumerate() {
            let ps: Vec<String> = p
                .iter()
                .map(|(re, im)| {
                    if *im == 0.0 {
                        format!("{re:.4}")
                    } else {
                        format!("{re:.4}{im:+.4}i")
                    }
                })
                .collect();
            let _ = writeln!(
                s,
                "poles{} = {}",
                if self.poles.len() > 1 {
                    format!(" model {}", i + 1)
                } else {
                    String::new()
                },
                ps.join(", ")
            );
        }
        if let Some(f) = &self.feedback {
            let pdc = "n/a for PDC".to_string();
            if let Some(g) = f.gamma {
                let optimum = f
                    .gamma_optimal
                    .map_or(String::new(), |o| format!("optimum {o:.6}, "));
                let achieved = f.gamma_achieved.map_or(pdc.clone(), |v| format!("{v:.6}"));
                let _ = writeln!(s, "H∞: γ = {g:.6} ({optimum}closed loop {achieved})");
            }
            if let Some(h) = f.h2_bound {
                let achieved = f.h2_achieved.map_or(pdc, |v| format!("{v:.6}"));
                let _ = writeln!(s, "H2: bound {h:.6} (closed loop {achieved})");
            }
            if let Some(d) = f.suboptimality {
                let _ = writeln!(s, "objective within {:.1} % of its optimum", 100.0 * d);
            }
        }
        let _ = writeln!(s, "certificate: {}", self.certificate);
        s
    }

    pub fn gains_file(&self) -> GainsFile {
        GainsFile {
            method: format!("{:?}", self.method).to_lowercase(),
            convention: match self.method {
                Method::Kalman | Method::Observer => "x̂ correction L (y − C x̂)".into(),
                _ => "u = -K x".into(),
            },
            gains: self.gains.iter().map(matrix_to_rows).collect(),
            gamma: self
                .feedback
                .as_ref()
                .and_then(|f| f.gamma)
                .or(self.ilmi.as_ref().map(|d| d.gamma_least)),
            h2: self.feedback.as_ref().and_then(|f| f.h2_bound),
        }
    }
}
