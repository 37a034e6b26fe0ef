//! Fuzzy inference for rule-table controllers: triangular input sets, a rule table, output sets
//! that are triangles (Mamdani) or singletons, and defuzzification by the weighted mean of the
//! fired output sets' centroids (the centre-of-sets method, which for singletons is the classic
//! zero-order Sugeno output). Rule strength is the minimum of the antecedents' memberships.

use serde::Deserialize;

/// A triangular set (a, b, c): 0 at a, 1 at b, 0 at c; `a = b` or `b = c` makes a shoulder that
/// stays at 1 beyond b.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
pub struct Triangle(pub f64, pub f64, pub f64);

impl Triangle {
    pub fn grade(&self, z: f64) -> f64 {
        let Triangle(a, b, c) = *self;
        if z <= b {
            if a == b {
                1.0
            } else {
                ((z - a) / (b - a)).clamp(0.0, 1.0)
            }
        } else if b == c {
            1.0
        } else {
            ((c - z) / (c - b)).clamp(0.0, 1.0)
        }
    }
}

/// An output set.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum OutputSet {
    /// A triangle (a, b, c); its centroid (a + b + c)/3 stands for it.
    Triangle {
        a: f64,
        b: f64,
        c: f64,
    },
    Singleton {
        at: f64,
    },
}

impl OutputSet {
    pub fn centroid(&self) -> f64 {
        match *self {
            OutputSet::Triangle { a, b, c } => (a + b + c) / 3.0,
            OutputSet::Singleton { at } => at,
        }
    }
}

/// Two inputs, each with its sets, and a table: `table[i][j]` is the output set for input 1 in
/// set i and input 2 in set j.
#[derive(Clone, Debug, PartialEq)]
pub struct RuleTable {
    pub input1: Vec<Triangle>,
    pub input2: Vec<Triangle>,
    pub outputs: Vec<OutputSet>,
    pub table: Vec<Vec<usize>>,
}

impl RuleTable {
    /// Checks sizes and indices; returns what is wrong.
    pub fn check(&self) -> Result<(), String> {
        if self.table.len() != self.input1.len()
            || self.table.iter().any(|r| r.len() != self.input2.len())
        {
            return Err(format!(
                "the rule table must be {}×{} (sets of input 1 × sets of input 2)",
                self.input1.len(),
                self.input2.len()
            ));
        }
        if let Some(bad) = self
            .table
            .iter()
            .flatten()
            .find(|o| **o >= self.outputs.len())
        {
            return Err(format!(
                "rule output {bad} does not name one of the {} output sets",
                self.outputs.len()
            ));
        }
        for t in self.input1.iter().chain(&self.input2) {
            if !(t.0 <= t.1 && t.1 <= t.2) || t.0 == t.2 {
                return Err(format!(
                    "set ({}, {}, {}) needs a ≤ b ≤ c and a < c",
                    t.0, t.1, t.2
                ));
            }
        }
        Ok(())
    }

    /// The crisp output for inputs (z1, z2); 0 when no rule fires.
    pub fn infer(&self, z1: f64, z2: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (i, s1) in self.input1.iter().enumerate() {
            let g1 = s1.grade(z1);
            if g1 == 0.0 {
                continue;
            }
            for (j, s2) in self.input2.iter().enumerate() {
                let w = g1.min(s2.grade(z2));
                if w > 0.0 {
                    num += w * self.outputs[self.table[i][j]].centroid();
                    den += w;
                }
            }
        }
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }
}
