//! A constant input, held for the whole run (u = 0 releases the plant passively).

use nalgebra::DVector;

use super::Controller;

#[derive(Clone, Debug)]
pub struct ConstantInput {
    pub u: DVector<f64>,
    pub period_s: f64,
}

impl Controller for ConstantInput {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn describe(&self) -> String {
        format!("constant u = {:?}", self.u.as_slice())
    }

    fn update(&mut self, _t_s: f64, _x: &DVector<f64>) -> DVector<f64> {
        self.u.clone()
    }

    fn update_into(&mut self, _t_s: f64, _x: &DVector<f64>, u: &mut DVector<f64>) {
        u.copy_from(&self.u);
    }

    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}
