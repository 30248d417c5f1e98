//! A configuration function that vanishes at every singular configuration of the tracking
//! task: the manipulability (5.4) generalized to the stacked Jacobians of all tracked bodies.

use std::cell::RefCell;

use nalgebra::DMatrix;
use smm_dynamics::lu::lu_factor;
use smm_dynamics::{Model, State, Workspace, body_jacobian, forward_kinematics};

use super::{BarrierError, Configuration, parameter};

/// Central-difference step [rad or m] of the gradient. Forward differences would save D
/// evaluations but, with the round-off of `w_T` itself (≈ 1e-13), lose two orders of accuracy.
const GRADIENT_STEP: f64 = 1e-6;

/// Step [rad or m] of the second difference along Γ̇ (the curvature term of ḧ).
const CURVATURE_STEP: f64 = 1e-4;

/// The manipulability of the tracking task, `w_T(Γ) = √det(J_Tᵀ J_T)` (or `√det(J_T J_Tᵀ)`
/// when `J_T` has fewer rows than columns), with `J_T` the body Jacobians (2.54) of the
/// tracked bodies stacked, each without its scalar rows (6 × D, as in (5.4)).
///
/// Why the stack. With the end effector alone this is the manipulability index (5.4). But the
/// tracking controller (3.104) also holds the base (the thesis: the cart on the rail), so the
/// matrix `E` it inverts loses rank whenever `J_T` does, and `J_T` loses rank at every
/// singularity of the arm — shoulder, elbow, wrist — even where the rail keeps (5.4) of the
/// end effector alone well away from zero. On the thesis's circle with the thesis's barriers,
/// the cart drifts along the rail and the arm runs into a singularity that neither `h_e` nor
/// `h_w` sees, while (5.4) stays at 0.44 (`tests/cbf_tracking.rs`).
///
/// The Jacobians are in body axes, so `w_T` does not depend on the base pose. Its gradient is
/// taken by central differences (step 1e-6) and its curvature along Γ̇ by a central second
/// difference (step 1e-4), and the value at Γ is kept between the calls: `2D + 3` evaluations
/// of the kinematics per QP row (about 1.4 µs each on the thesis model). The model is cloned
/// and the evaluations use buffers made once, so nothing is allocated per row.
#[derive(Debug)]
pub struct TaskManipulability {
    model: Model,
    bodies: Vec<usize>,
    coordinates: Vec<usize>,
    scratch: RefCell<Scratch>,
}

#[derive(Debug)]
struct Scratch {
    ws: Workspace,
    state: State,
    jacobian: DMatrix<f64>,
    stacked: DMatrix<f64>,
    gram: DMatrix<f64>,
    pivots: Vec<usize>,
    probe: Vec<f64>,
    /// The last Γ at which `w_T` itself was asked for, and its value.
    centre: Vec<f64>,
    centre_value: f64,
}

/// The six rows of a body Jacobian (2.54) that carry ω and v: all but the scalar rows 0 and 4.
const TWIST_ROWS: [usize; 6] = [1, 2, 3, 5, 6, 7];

impl TaskManipulability {
    /// `w_T` for the tracked `bodies` of `model` (the thesis: the cart and the end effector).
    /// Refuses an empty list and bodies that do not exist.
    pub fn new(model: &Model, bodies: &[usize]) -> Result<Self, BarrierError> {
        if bodies.is_empty() {
            return Err(parameter(
                "bodies",
                0.0,
                "at least one tracked body is needed",
            ));
        }
        if let Some(&b) = bodies.iter().find(|&&b| b >= model.n_bodies()) {
            return Err(parameter("body", b as f64, "no such body in the model"));
        }
        let d = model.dof();
        let rows = 6 * bodies.len();
        let size = rows.min(d);
        Ok(Self {
            model: model.clone(),
            bodies: bodies.to_vec(),
            coordinates: (0..d).collect(),
            scratch: RefCell::new(Scratch {
                ws: Workspace::new(model),
                state: State::new(model),
                jacobian: DMatrix::zeros(8, d),
                stacked: DMatrix::zeros(rows, d),
                gram: DMatrix::zeros(size, size),
                pivots: vec![0; size],
                probe: vec![0.0; d],
                centre: vec![f64::NAN; d],
                centre_value: f64::NAN,
            }),
        })
    }

    /// The tracked bodies whose Jacobians are stacked.
    pub fn bodies(&self) -> &[usize] {
        &self.bodies
    }

    /// `w_T` at Γ = `s.probe`.
    fn eval(&self, s: &mut Scratch) -> f64 {
        let Scratch {
            ws,
            state,
            jacobian,
            stacked,
            gram,
            pivots,
            probe,
            ..
        } = s;
        state.gamma_mut().copy_from_slice(probe);
        forward_kinematics(&self.model, ws, state);
        for (k, &body) in self.bodies.iter().enumerate() {
            body_jacobian(&self.model, ws, probe, body, jacobian);
            for (r, &row) in TWIST_ROWS.iter().enumerate() {
                stacked.row_mut(6 * k + r).copy_from(&jacobian.row(row));
            }
        }
        if stacked.nrows() >= stacked.ncols() {
            gram.gemm_tr(1.0, stacked, stacked, 0.0);
        } else {
            for a in 0..gram.nrows() {
                for b in 0..gram.ncols() {
                    gram[(a, b)] = stacked.row(a).dot(&stacked.row(b));
                }
            }
        }
        determinant(gram, pivots).max(0.0).sqrt()
    }

    /// `w_T(Γ + s v)`.
    fn along(&self, s: &mut Scratch, gamma: &[f64], v: &[f64], step: f64) -> f64 {
        for ((p, g), dv) in s.probe.iter_mut().zip(gamma).zip(v) {
            *p = g + step * dv;
        }
        self.eval(s)
    }

    /// `w_T(Γ)`, evaluated once for the several calls that one barrier row makes at Γ.
    fn at_centre(&self, s: &mut Scratch, gamma: &[f64]) -> f64 {
        if s.centre.as_slice() != gamma {
            s.probe.copy_from_slice(gamma);
            s.centre_value = self.eval(s);
            s.centre.copy_from_slice(gamma);
        }
        s.centre_value
    }
}

/// The determinant of `a` (destroyed) by LU with partial pivoting; 0 if a pivot vanishes.
fn determinant(a: &mut DMatrix<f64>, pivots: &mut [usize]) -> f64 {
    if lu_factor(a, pivots).is_none() {
        return 0.0;
    }
    let swaps = pivots.iter().enumerate().filter(|(k, p)| k != *p).count();
    let sign = if swaps % 2 == 0 { 1.0 } else { -1.0 };
    (0..a.nrows()).fold(sign, |product, k| product * a[(k, k)])
}

impl Configuration for TaskManipulability {
    fn coordinates(&self) -> &[usize] {
        &self.coordinates
    }

    fn h(&self, gamma: &[f64]) -> f64 {
        if gamma.len() != self.coordinates.len() {
            return f64::NAN;
        }
        self.at_centre(&mut self.scratch.borrow_mut(), gamma)
    }

    fn gradient(&self, gamma: &[f64], f: &mut dyn FnMut(usize, f64)) {
        let d = self.coordinates.len();
        if gamma.len() != d {
            return;
        }
        let mut s = self.scratch.borrow_mut();
        for k in 0..d {
            s.probe.copy_from_slice(gamma);
            s.probe[k] += GRADIENT_STEP;
            let up = self.eval(&mut s);
            s.probe[k] = gamma[k] - GRADIENT_STEP;
            let down = self.eval(&mut s);
            f(k, (up - down) / (2.0 * GRADIENT_STEP));
        }
    }

    fn curvature(&self, gamma: &[f64], v: &[f64]) -> f64 {
        let d = self.coordinates.len();
        if gamma.len() != d || v.len() != d {
            return f64::NAN;
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        // vᵀ∇²h v = d²/ds² h(Γ + s v), by a second difference with |s v| = CURVATURE_STEP.
        let step = CURVATURE_STEP / norm;
        let mut s = self.scratch.borrow_mut();
        let up = self.along(&mut s, gamma, v, step);
        let down = self.along(&mut s, gamma, v, -step);
        let centre = self.at_centre(&mut s, gamma);
        (up - 2.0 * centre + down) / (step * step)
    }
}
