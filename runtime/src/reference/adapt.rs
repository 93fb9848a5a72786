//! Reference adapters used by synthesis: the language gives a value per *selected* axis, the
//! controller wants references in the task's full space (6 Cartesian rows, or one per joint).

use nalgebra::UnitQuaternion;
use taskc_lang::ir::Expr;

use super::tape::Tape;
use super::{RefSample, Reference};

/// A reference of `rows.len()` compact values written into the given rows of the full space;
/// the other rows hold the task's state at start (so they never pull the task anywhere, should
/// an axis that is not selected ever be read).
#[derive(Debug)]
pub struct Scatter {
    inner: Box<dyn Reference>,
    rows: Vec<usize>,
    compact: RefSample,
    compact_state: Vec<f64>,
    rest: Vec<f64>,
}

impl Scatter {
    /// `inner` writes `rows.len()` values; they go to `rows` of a full space of `full` rows.
    pub fn new(inner: Box<dyn Reference>, rows: Vec<usize>, full: usize) -> Self {
        let k = rows.len();
        Scatter {
            inner,
            rows,
            compact: RefSample::zeros(k),
            compact_state: vec![0.0; k],
            rest: vec![0.0; full],
        }
    }

    fn gather(&mut self, xi: &[f64]) {
        for (c, &r) in self.compact_state.iter_mut().zip(&self.rows) {
            *c = xi.get(r).copied().unwrap_or(0.0);
        }
    }
}

impl Reference for Scatter {
    fn start(&mut self, xi0: &[f64], orientation0: Option<&UnitQuaternion<f64>>) {
        for (r, x) in self.rest.iter_mut().zip(xi0) {
            *r = *x;
        }
        self.gather(xi0);
        self.inner.start(&self.compact_state, orientation0);
    }

    fn observe(&mut self, xi: &[f64]) {
        self.gather(xi);
        self.inner.observe(&self.compact_state);
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        self.inner.sample(t, &mut self.compact);
        crate::kernels::copy(&mut out.value, &self.rest);
        out.rate.fill(0.0);
        out.accel.fill(0.0);
        for (c, &r) in self.rows.iter().enumerate() {
            out.value[r] = self.compact.value[c];
            out.rate[r] = self.compact.rate[c];
            out.accel[r] = self.compact.accel[c];
        }
    }
}

/// A pose reference from two sources: rows 0–2 from `position`, rows 3–5 from `orientation`
/// (Table 3.5: `position: fn(t) […] m, orientation: init`).
#[derive(Debug)]
pub struct Blocks {
    position: Box<dyn Reference>,
    orientation: Box<dyn Reference>,
    scratch: RefSample,
}

impl Blocks {
    /// Both sources write the full 6-row space; each contributes its own block.
    pub fn new(position: Box<dyn Reference>, orientation: Box<dyn Reference>) -> Self {
        Blocks {
            position,
            orientation,
            scratch: RefSample::zeros(6),
        }
    }
}

impl Reference for Blocks {
    fn start(&mut self, xi0: &[f64], orientation0: Option<&UnitQuaternion<f64>>) {
        self.position.start(xi0, orientation0);
        self.orientation.start(xi0, orientation0);
    }

    fn observe(&mut self, xi: &[f64]) {
        self.position.observe(xi);
        self.orientation.observe(xi);
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        self.position.sample(t, out);
        self.orientation.sample(t, &mut self.scratch);
        for r in 3..6.min(out.value.len()) {
            out.value[r] = self.scratch.value[r];
            out.rate[r] = self.scratch.rate[r];
            out.accel[r] = self.scratch.accel[r];
        }
    }
}

/// A fixed position goal (a scene object plus an offset) on rows 0–2; the orientation rows hold
/// the orientation at start.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionGoal {
    goal: [f64; 3],
    hold: Vec<f64>,
}

impl PositionGoal {
    /// The goal, world frame, m.
    pub fn new(goal: [f64; 3]) -> Self {
        PositionGoal {
            goal,
            hold: Vec::new(),
        }
    }
}

impl Reference for PositionGoal {
    fn start(&mut self, xi0: &[f64], _orientation0: Option<&UnitQuaternion<f64>>) {
        self.hold = xi0.to_vec();
    }

    fn sample(&mut self, _t: f64, out: &mut RefSample) {
        for (r, v) in out.value.iter_mut().enumerate() {
            *v = match r {
                0..3 => self.goal[r],
                _ => self.hold.get(r).copied().unwrap_or(0.0),
            };
        }
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

/// A function of time (`fn(t) …`): one expression per compact row (a scalar body is repeated),
/// evaluated with its exact derivatives and scaled to SI.
#[derive(Debug)]
pub struct Function {
    /// The expressions compiled together (shared subexpressions once, constants folded).
    tape: Tape,
    /// Per expression, the factor that turns its values into SI.
    scales: Vec<f64>,
}

impl Function {
    /// `exprs` has one entry per compact row; `scale` turns the values into SI.
    pub fn new(exprs: Vec<Expr>, scale: f64) -> Self {
        let scales = vec![scale; exprs.len()];
        Function::with_scales(exprs, scales)
    }

    /// [`Function::new`] with a scale per expression (the blocks of a pose in their units);
    /// a missing scale is 1.
    pub fn with_scales(exprs: Vec<Expr>, mut scales: Vec<f64>) -> Self {
        scales.resize(exprs.len(), 1.0);
        Function {
            tape: Tape::new(&exprs),
            scales,
        }
    }
}

impl Reference for Function {
    fn sample(&mut self, t: f64, out: &mut RefSample) {
        self.tape.eval(t);
        for k in 0..self.tape.len().min(out.value.len()) {
            let (j, scale) = (self.tape.output(k), self.scales[k]);
            out.value[k] = j.v * scale;
            out.rate[k] = j.d * scale;
            out.accel[k] = j.dd * scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Constant;

    #[test]
    fn scatter_writes_selected_rows_and_holds_the_rest() {
        let mut s = Scatter::new(Box::new(Constant(vec![7.0, 9.0])), vec![1, 3], 4);
        s.start(&[1.0, 2.0, 3.0, 4.0], None);
        let mut out = RefSample::zeros(4);
        s.sample(0.0, &mut out);
        assert_eq!(out.value, [1.0, 7.0, 3.0, 9.0]);
        assert_eq!(out.rate, [0.0; 4]);
    }

    #[test]
    fn blocks_take_position_and_orientation_rows_from_their_sources() {
        let mut b = Blocks::new(
            Box::new(Constant(vec![1.0; 6])),
            Box::new(Constant(vec![2.0; 6])),
        );
        let mut out = RefSample::zeros(6);
        b.sample(0.0, &mut out);
        assert_eq!(out.value, [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    }

    #[test]
    fn position_goal_holds_the_initial_orientation() {
        let mut g = PositionGoal::new([0.7, 0.0, 0.7]);
        g.start(&[0.1, 0.2, 0.3, 0.01, 0.02, 0.03], None);
        let mut out = RefSample::zeros(6);
        g.sample(1.0, &mut out);
        assert_eq!(out.value, [0.7, 0.0, 0.7, 0.01, 0.02, 0.03]);
    }
}
