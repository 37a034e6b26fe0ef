//! The arrays one evaluation of the generic twin's vector field works in, kept between
//! evaluations (per thread for `f64`), so that a step allocates nothing once they have grown to
//! the tree's size.

use std::cell::RefCell;
use std::fmt;

use thread_local::ThreadLocal;

use super::aba::AbaWork;
use super::scalar::Real;
use super::spatial::Transform;
use super::RigidModel;

/// Every tree joint's position, rate and generalised force for one evaluation.
#[derive(Clone, Debug)]
pub struct JointArrays<T: Real> {
    pub q: Vec<T>,
    pub qd: Vec<T>,
    pub tau: Vec<T>,
}

impl<T: Real> Default for JointArrays<T> {
    fn default() -> Self {
        Self {
            q: Vec::new(),
            qd: Vec::new(),
            tau: Vec::new(),
        }
    }
}

impl<T: Real> JointArrays<T> {
    /// The tree's joints at the interleaved state `x` of `model` (mimic joints from the joints
    /// they follow), with external joint forces `ext` on the independent joints and the inputs
    /// `u` on the joints `input_joint`.
    pub fn fill_from(
        &mut self,
        model: &RigidModel,
        x: &[T],
        ext: &[f64],
        u: &[T],
        input_joint: &[usize],
    ) {
        let n = model.dof();
        let bodies = model.tree.bodies.len();
        self.q.clear();
        self.qd.clear();
        match &model.coupling {
            None => {
                self.q.extend((0..n).map(|i| x[2 * i]));
                self.qd.extend((0..n).map(|i| x[2 * i + 1]));
            }
            Some(c) => {
                let qr: Vec<T> = (0..n).map(|i| x[2 * i]).collect();
                let qdr: Vec<T> = (0..n).map(|i| x[2 * i + 1]).collect();
                let (q, qd) = c.expand(&qr, &qdr);
                self.q.extend(q);
                self.qd.extend(qd);
            }
        }
        self.tau.clear();
        self.tau.resize(bodies, T::zero());
        for (k, v) in ext.iter().enumerate().take(n) {
            let body = model.coupling.as_ref().map_or(k, |c| c.independent[k]);
            self.tau[body] = T::from_f64(*v);
        }
        for (k, &j) in input_joint.iter().enumerate() {
            self.tau[j] += u[k];
        }
    }
}

/// The arrays of one evaluation: the joints', the joint transforms, the generalised forces with
/// damping and friction, q̈, and the articulated-body algorithm's.
#[derive(Clone, Debug)]
pub struct Work<T: Real> {
    pub joint: JointArrays<T>,
    pub xs: Vec<Transform<T>>,
    pub total: Vec<T>,
    pub qdd: Vec<T>,
    pub aba: AbaWork<T>,
}

impl<T: Real> Default for Work<T> {
    fn default() -> Self {
        Self {
            joint: JointArrays::default(),
            xs: Vec::new(),
            total: Vec::new(),
            qdd: Vec::new(),
            aba: AbaWork::default(),
        }
    }
}

/// Each thread's [`Work`] in `f64`: a model shared between threads (a sweep's) gives each its
/// own arrays. A clone starts empty.
#[derive(Default)]
pub struct PerThread(ThreadLocal<RefCell<Work<f64>>>);

impl PerThread {
    /// `f` in this thread's arrays (fresh ones if they are in use further up the stack).
    pub fn with<R>(&self, f: impl FnOnce(&mut Work<f64>) -> R) -> R {
        let cell = self.0.get_or_default();
        match cell.try_borrow_mut() {
            Ok(mut work) => f(&mut work),
            Err(_) => f(&mut Work::default()),
        }
    }
}

impl Clone for PerThread {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl fmt::Debug for PerThread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("PerThread")
    }
}
