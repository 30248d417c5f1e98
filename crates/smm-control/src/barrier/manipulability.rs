//! A configuration function that vanishes at every singular configuration of the tracking
//! task: the manipulability (5.4) generalized to the stacked Jacobians of all tracked bodies.

use std::cell::RefCell;

use dq::DualQuaternion;
use dq::cholesky::{
    back_substitute, back_substitute_rows, cholesky_factor, dot, forward_substitute,
    forward_substitute_rows, gram_lower,
};
use nalgebra::{DMatrix, Vector3};
use smm_dynamics::{JointType, Model, State, Workspace, body_jacobian, forward_kinematics};

use super::{BarrierError, Configuration, parameter};

/// Central-difference step [rad or m] of the fallback gradient (at a singular Gram matrix).
/// Forward differences would save D evaluations but, with the round-off of `w_T` itself
/// (≈ 1e-13), lose two orders of accuracy.
const GRADIENT_STEP: f64 = 1e-6;

/// Step [rad or m] of the forward difference of the analytic gradient along Γ̇ (the curvature
/// term of ḧ where it is not in closed form: a spherical joint on a tracked body's path, a
/// singular Gram matrix). The gradient's own round-off, up to ≈ 1e-10 where `w_T` is small, bounds any
/// difference of it: at 1e-7 the error is 8e-4, at 1e-6 1e-5, at this step 4e-6 (relative to
/// 1 + w_T, against a central difference of the gradient and against Richardson differences
/// of `w_T`, `tests/task_manipulability.rs`); the central difference of step 1e-5 this
/// replaced, one evaluation dearer, agreed with the latter to 7.5e-5.
const CURVATURE_STEP: f64 = 3e-6;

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
/// `h_w` sees, while (5.4) stays at 0.44 (`tests/circle_tracking.rs`).
///
/// The Jacobians are in body axes, so `w_T` does not depend on the base pose.
///
/// The gradient is analytic, from one evaluation of the kinematics: with `G = J_Tᵀ J_T` and
/// `P = J_T G⁻¹` (or `G = J_T J_Tᵀ`, `P = G⁻¹ J_T`), `∂w_T/∂Γ_m = w_T Σ P_{rn} ∂(J_T)_{rn}/∂Γ_m`.
/// The derivative of a body-axes column `J_n = (ω, v)` with respect to a coordinate `m` of a
/// joint between joint n's and the body (strictly: another joint, nearer the body) is the Lie
/// bracket `∂J_n/∂Γ_m = [J_n, J_m] = (ω_n × ω_m, ω_n × v_m + v_n × ω_m)`, and zero for the
/// joints nearer the base. This holds for every joint type, since each screw column is the
/// joint's velocity in its own moved frame per unit rate. A joint's columns depend on its own
/// coordinates only for S, whose `M(φ, θ)` of (2.51) is differentiated in closed form; R, P, C
/// and U have constant columns in their moved frames. The bracket is bilinear, so the sums over
/// `m` are brackets with running sums along each tracked body's path: D brackets a body, not
/// D²/2. `G` is factored by Cholesky, `G = L Lᵀ`, so `w_T = Π L_kk`. Where `G` is singular
/// (`w_T = 0`, a kink of the square root), the gradient falls back to central differences
/// (step 1e-6, 2D evaluations). The curvature along Γ̇ is in closed form too, from the same
/// brackets and `L` (`analytic_curvature`); with a spherical joint on a path, or at a singular
/// Gram matrix, it is a forward difference of the gradient from Γ (step 3e-6): one more
/// evaluation. The value and the gradient at Γ are kept between the calls, so one barrier row
/// costs one evaluation of the kinematics and the Jacobians (about 1.4 µs on the thesis
/// model), one gradient and one curvature. The model is cloned and the evaluations use
/// buffers made once, so nothing is allocated per row.
#[derive(Debug)]
pub struct TaskManipulability {
    model: Model,
    bodies: Vec<usize>,
    coordinates: Vec<usize>,
    path: Vec<PathJoint>,
    spherical: Vec<SphericalJoint>,
    scratch: RefCell<Scratch>,
}

/// A joint on the path of tracked body `block` to the base, its coordinates `offset..offset +
/// dof`: the columns of that block whose derivatives by a coordinate `m` nearer the body are
/// the Lie brackets `[J_n, J_m]`. Kept block by block, each from the body toward the base.
#[derive(Clone, Copy, Debug)]
struct PathJoint {
    block: usize,
    offset: usize,
    dof: usize,
}

/// A spherical joint on the path of tracked body `body` (block `block`): its columns depend on
/// its own angles φ, θ.
#[derive(Clone, Copy, Debug)]
struct SphericalJoint {
    block: usize,
    body: usize,
    joint: usize,
    offset: usize,
}

#[derive(Debug)]
struct Scratch {
    ws: Workspace,
    state: State,
    jacobian: DMatrix<f64>,
    stacked: DMatrix<f64>,
    /// `G`, then its Cholesky factor `L` (lower triangle).
    gram: DMatrix<f64>,
    probe: Vec<f64>,
    /// The point at which a gradient is taken.
    base: Vec<f64>,
    /// `P` (rows × D), and `K = J_T L⁻ᵀ` (`J_T` tall) or `L⁻¹ J_T` (wide), rows × D.
    weights: DMatrix<f64>,
    k: DMatrix<f64>,
    /// The last gradient taken.
    grad: Vec<f64>,
    /// The last Γ at which `w_T` itself was asked for, its value and, if `has_gradient`, its
    /// gradient.
    centre: Vec<f64>,
    centre_value: f64,
    centre_gradient: Vec<f64>,
    has_gradient: bool,
    /// Whether `J_T`, the factors of `G` and `P` are still those of the centre's analytic
    /// gradient (no other evaluation since).
    factored_centre: bool,
    /// `J̇_T` and `J̈_T` along a direction v, `C` of `J̇_T` as `K` of `J_T` (each rows × D), and
    /// `B = Kᵀ C` (tall) or `K Cᵀ` (wide), for the curvature.
    jdot: DMatrix<f64>,
    jddot: DMatrix<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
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
        let (mut path, mut spherical) = (Vec::new(), Vec::new());
        for (block, &body) in bodies.iter().enumerate() {
            // The joints from the body back to the base, the nearest the body first.
            let mut b = body;
            while let Some(j) = model.parent_joint(b) {
                let joint = &model.joints()[j];
                path.push(PathJoint {
                    block,
                    offset: joint.gamma_offset,
                    dof: joint.dof(),
                });
                if joint.kind == JointType::Spherical {
                    spherical.push(SphericalJoint {
                        block,
                        body,
                        joint: j,
                        offset: joint.gamma_offset,
                    });
                }
                b = joint.parent;
            }
        }
        Ok(Self {
            model: model.clone(),
            bodies: bodies.to_vec(),
            coordinates: (0..d).collect(),
            path,
            spherical,
            scratch: RefCell::new(Scratch {
                ws: Workspace::new(model),
                state: State::new(model),
                jacobian: DMatrix::zeros(8, d),
                stacked: DMatrix::zeros(rows, d),
                gram: DMatrix::zeros(size, size),
                probe: vec![0.0; d],
                base: vec![0.0; d],
                weights: DMatrix::zeros(rows, d),
                k: DMatrix::zeros(rows, d),
                grad: vec![0.0; d],
                centre: vec![f64::NAN; d],
                centre_value: f64::NAN,
                centre_gradient: vec![0.0; d],
                has_gradient: false,
                factored_centre: false,
                jdot: DMatrix::zeros(rows, d),
                jddot: DMatrix::zeros(rows, d),
                c: DMatrix::zeros(rows, d),
                b: DMatrix::zeros(size, size),
            }),
        })
    }

    /// The tracked bodies whose Jacobians are stacked.
    pub fn bodies(&self) -> &[usize] {
        &self.bodies
    }

    /// `w_T` at Γ = `s.probe`; leaves the kinematics, `J_T` and the Cholesky factor `L` of its
    /// Gram matrix `G` in `s`, so that `w_T = √det G = Π L_kk`. `None` for the value where
    /// `G` is not positive definite to round-off (then `w_T = 0`).
    fn eval_factored(&self, s: &mut Scratch) -> Option<f64> {
        s.factored_centre = false;
        let Scratch {
            ws,
            state,
            jacobian,
            stacked,
            gram,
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
        // G = J_Tᵀ J_T (tall; its lower triangle, all the factorization reads) or J_T J_Tᵀ
        // (wide).
        if stacked.nrows() >= stacked.ncols() {
            gram_lower(stacked.as_slice(), stacked.nrows(), gram.as_mut_slice());
        } else {
            short_product(stacked, stacked, gram);
        }
        let n = gram.nrows();
        cholesky_factor(gram.as_mut_slice(), n)?;
        Some((0..n).map(|k| gram[(k, k)]).product())
    }

    /// `w_T` at Γ = `s.probe`.
    fn eval(&self, s: &mut Scratch) -> f64 {
        self.eval_factored(s).unwrap_or(0.0)
    }

    /// `w_T` and its gradient (into `s.grad`) at Γ = `s.base`: analytic where `w_T > 0`, by
    /// central differences where the Gram matrix is singular.
    fn gradient_at(&self, s: &mut Scratch) -> f64 {
        s.probe.copy_from_slice(&s.base);
        match self.eval_factored(s) {
            Some(w) if w > 0.0 => {
                self.analytic_gradient(s, w);
                w
            }
            value => {
                let w = value.unwrap_or(0.0);
                self.difference_gradient(s);
                w
            }
        }
    }

    /// `∇w_T = w_T Σ P_{rn} ∂(J_T)_{rn}/∂Γ` into `s.grad`, from the state `eval_factored`
    /// left at Γ with the value `w`.
    fn analytic_gradient(&self, s: &mut Scratch, w: f64) {
        let Scratch {
            ws,
            stacked,
            gram,
            weights,
            k,
            grad,
            base,
            ..
        } = s;
        // P = J G⁻¹ = K L⁻¹ (`J` tall), or G⁻¹ J = L⁻ᵀ K (wide).
        k.copy_from(stacked);
        substitute(gram, k, Substitution::Forward);
        weights.copy_from(k);
        substitute(gram, weights, Substitution::Back);
        grad.fill(0.0);
        // ∂w_T/∂Γ_m / w_T = Σ_n P_n · [J_n, J_m] over the columns n farther from the body than
        // m, = Q · J_m with Q = Σ_n ad*(J_n) P_n, (p_ω × ω_n + p_v × v_n, p_v × ω_n): one sum
        // per block from the base toward the body.
        for block in self.path.chunk_by(|a, b| a.block == b.block) {
            let mut q = (Vector3::zeros(), Vector3::zeros());
            for joint in block.iter().rev() {
                let columns = joint.offset..joint.offset + joint.dof;
                for m in columns.clone() {
                    let (w_m, v_m) = twist(stacked, joint.block, m);
                    grad[m] += q.0.dot(&w_m) + q.1.dot(&v_m);
                }
                for n in columns {
                    let ((w_n, v_n), (p_w, p_v)) = (
                        twist(stacked, joint.block, n),
                        twist(weights, joint.block, n),
                    );
                    q.0 += p_w.cross(&w_n) + p_v.cross(&v_n);
                    q.1 += p_v.cross(&w_n);
                }
            }
        }
        for sj in &self.spherical {
            // The body-axes images A_i of a unit rotation about the joint's axis i, and the
            // derivatives of the columns M_1 = (0, cφ, −sφ), M_2 = (−sθ, cθ sφ, cθ cφ) of
            // (2.51) by φ and θ.
            let q_b_j = ws.joint_frame_pose(sj.joint).conj() * ws.body_pose(sj.body);
            let (sp, cp) = base[sj.offset].sin_cos();
            let (st, ct) = base[sj.offset + 1].sin_cos();
            let (p1, p2) = (
                twist(weights, sj.block, sj.offset + 1),
                twist(weights, sj.block, sj.offset + 2),
            );
            let (mut c1, mut c2) = (Vector3::zeros(), Vector3::zeros());
            for i in 0..3 {
                let image = q_b_j
                    .to_local(DualQuaternion::pure(Vector3::ith(i, 1.0), Vector3::zeros()))
                    .to_vec8();
                let (a_w, a_v) = (
                    Vector3::new(image[1], image[2], image[3]),
                    Vector3::new(image[5], image[6], image[7]),
                );
                c1[i] = p1.0.dot(&a_w) + p1.1.dot(&a_v);
                c2[i] = p2.0.dot(&a_w) + p2.1.dot(&a_v);
            }
            let dm1_dphi = Vector3::new(0.0, -sp, -cp);
            let dm2_dphi = Vector3::new(0.0, ct * cp, -ct * sp);
            let dm2_dtheta = Vector3::new(-ct, -st * sp, -st * cp);
            grad[sj.offset] += c1.dot(&dm1_dphi) + c2.dot(&dm2_dphi);
            grad[sj.offset + 1] += c2.dot(&dm2_dtheta);
        }
        for g in grad.iter_mut() {
            *g *= w;
        }
    }

    /// `vᵀ∇²w_T v`, the second derivative of `w_T(Γ + s v)` at s = 0, in closed form from what
    /// the analytic gradient left at Γ (the factor `L` of `G`, `K`, `P`; no spherical joint,
    /// whose columns depend on their own angles): along v, `J̇_n = Σ_m v_m [J_n, J_m]` and
    /// `J̈_n = Σ_m v_m ([J̇_n, J_m] + [J_n, J̇_m])` (the brackets of the gradient). For a tall
    /// `J = J_T` (`G = JᵀJ`), with `K = J L⁻ᵀ`, `C = J̇ L⁻ᵀ` and `B = Kᵀ C = L⁻¹ JᵀJ̇ L⁻ᵀ`:
    /// `ẇ_T = w_T a` for `a = ½ tr(G⁻¹ Ġ) = tr B`, and `ȧ = tr(G⁻¹ J̇ᵀJ̇) + tr(G⁻¹ JᵀJ̈) −
    /// tr(G⁻¹ Ġ G⁻¹ JᵀJ̇) = ‖C‖² + Σ P∘J̈ − Σ B∘(B + Bᵀ)`, so `ẅ_T = w_T (a² + ȧ)`; for a wide
    /// one the same of `J_Tᵀ` (`K = L⁻¹ J`, `C = L⁻¹ J̇`, `B = K Cᵀ`).
    fn analytic_curvature(&self, s: &mut Scratch, w: f64, v: &[f64]) -> f64 {
        let Scratch {
            stacked: j,
            gram,
            weights: p,
            k,
            jdot,
            jddot,
            c,
            b,
            ..
        } = s;
        let rows = j.nrows();
        let at = |block: usize, c: usize| c * rows + 6 * block;
        let (jv, jdv, jddv) = (j.as_slice(), jdot.as_mut_slice(), jddot.as_mut_slice());
        jdv.fill(0.0);
        jddv.fill(0.0);
        // J̇_n = [J_n, V], J̈_n = [J̇_n, V] + [J_n, W] with the sums V = Σ_m v_m J_m and
        // W = Σ_m v_m J̇_m over the columns nearer the body: one sum per block from the body.
        for block in self.path.chunk_by(|a, b| a.block == b.block) {
            let zero = (Vector3::zeros(), Vector3::zeros());
            let (mut sum_v, mut sum_w) = (zero, zero);
            for joint in block {
                let columns = joint.offset..joint.offset + joint.dof;
                for n in columns.clone() {
                    let o = at(joint.block, n);
                    let j_n = twist_at(jv, o);
                    let jd_n = lie_bracket(j_n, sum_v);
                    let (x, y) = (lie_bracket(jd_n, sum_v), lie_bracket(j_n, sum_w));
                    add_twist(jdv, o, 1.0, jd_n);
                    add_twist(jddv, o, 1.0, (x.0 + y.0, x.1 + y.1));
                }
                for n in columns {
                    let o = at(joint.block, n);
                    let (j_n, jd_n) = (twist_at(jv, o), twist_at(jdv, o));
                    sum_v = (sum_v.0 + j_n.0 * v[n], sum_v.1 + j_n.1 * v[n]);
                    sum_w = (sum_w.0 + jd_n.0 * v[n], sum_w.1 + jd_n.1 * v[n]);
                }
            }
        }
        c.copy_from(jdot);
        substitute(gram, c, Substitution::Forward);
        let n = gram.nrows();
        short_product(k, c, b);
        let (cv, bv) = (c.as_slice(), b.as_slice());
        let a: f64 = (0..n).map(|i| bv[i * n + i]).sum();
        let mut b_terms = 0.0;
        for col in 0..n {
            for row in 0..n {
                b_terms += bv[col * n + row] * (bv[col * n + row] + bv[row * n + col]);
            }
        }
        let a_dot = dot(cv, cv) + dot(p.as_slice(), jddot.as_slice()) - b_terms;
        w * (a * a + a_dot)
    }

    /// Central differences of `w_T` at Γ = `s.base` into `s.grad` (2D evaluations).
    fn difference_gradient(&self, s: &mut Scratch) {
        for k in 0..s.base.len() {
            s.probe.copy_from_slice(&s.base);
            s.probe[k] += GRADIENT_STEP;
            let up = self.eval(s);
            s.probe[k] = s.base[k] - GRADIENT_STEP;
            let down = self.eval(s);
            s.grad[k] = (up - down) / (2.0 * GRADIENT_STEP);
        }
    }

    /// `∇w_T · v` at Γ + `step` v.
    fn slope_along(&self, s: &mut Scratch, gamma: &[f64], v: &[f64], step: f64) -> f64 {
        for ((p, g), dv) in s.base.iter_mut().zip(gamma).zip(v) {
            *p = g + step * dv;
        }
        self.gradient_at(s);
        s.grad.iter().zip(v).map(|(g, dv)| g * dv).sum()
    }

    /// `w_T(Γ)`, evaluated once for the several calls that one barrier row makes at Γ.
    fn at_centre(&self, s: &mut Scratch, gamma: &[f64]) -> f64 {
        if s.centre.as_slice() != gamma {
            s.probe.copy_from_slice(gamma);
            s.centre_value = self.eval(s);
            s.centre.copy_from_slice(gamma);
            s.has_gradient = false;
        }
        s.centre_value
    }

    /// `∇w_T(Γ)` into `s.centre_gradient`, with the value, kept like [`Self::at_centre`].
    fn centre_gradient(&self, s: &mut Scratch, gamma: &[f64]) {
        if s.centre.as_slice() != gamma || !s.has_gradient {
            s.base.copy_from_slice(gamma);
            s.centre_value = self.gradient_at(s);
            s.centre_gradient.copy_from_slice(&s.grad);
            s.centre.copy_from_slice(gamma);
            s.has_gradient = true;
            // The gradient is analytic exactly where `w_T > 0` (`Self::gradient_at`).
            s.factored_centre = s.centre_value > 0.0;
        }
    }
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
        if gamma.len() != self.coordinates.len() {
            return;
        }
        let mut s = self.scratch.borrow_mut();
        self.centre_gradient(&mut s, gamma);
        for (k, &g) in s.centre_gradient.iter().enumerate() {
            f(k, g);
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
        let mut s = self.scratch.borrow_mut();
        self.centre_gradient(&mut s, gamma);
        if s.factored_centre && self.spherical.is_empty() {
            let w = s.centre_value;
            return self.analytic_curvature(&mut s, w, v);
        }
        // vᵀ∇²h v = d/ds (∇h(Γ + s v) · v), by a forward difference with |s v| = CURVATURE_STEP
        // from the gradient at Γ, which the barrier row has already asked for.
        let step = CURVATURE_STEP / norm;
        let here: f64 = s.centre_gradient.iter().zip(v).map(|(g, dv)| g * dv).sum();
        let ahead = self.slope_along(&mut s, gamma, v, step);
        (ahead - here) / step
    }
}

/// The twist `(ω, v)` of column `c` in block `block` of a stacked Jacobian (6 rows a block).
#[inline]
fn twist(m: &DMatrix<f64>, block: usize, c: usize) -> (Vector3<f64>, Vector3<f64>) {
    twist_at(m.as_slice(), c * m.nrows() + 6 * block)
}

/// `XᵀY` if `x` is tall (at least as many rows as columns), `XYᵀ` if it is wide, into `out`
/// (`n × n`, `n` the short side of `x` and `y`, which have the same shape): the Gram matrix
/// `G` of `J_T` and the `B` of the curvature.
fn short_product(x: &DMatrix<f64>, y: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let (rows, n) = (x.nrows(), out.nrows());
    let (xv, yv, ov) = (x.as_slice(), y.as_slice(), out.as_mut_slice());
    if rows >= x.ncols() {
        // (XᵀY)_ab = X_aᵀ Y_b over the columns.
        for (oc, yc) in ov.chunks_exact_mut(n).zip(yv.chunks_exact(rows)) {
            for (o, xc) in oc.iter_mut().zip(xv.chunks_exact(rows)) {
                *o = dot(xc, yc);
            }
        }
    } else {
        // XYᵀ = Σ_k X_k Y_kᵀ over the columns.
        ov.fill(0.0);
        for (xc, yc) in xv.chunks_exact(n).zip(yv.chunks_exact(n)) {
            for (oc, &y_b) in ov.chunks_exact_mut(n).zip(yc) {
                for (o, &x_a) in oc.iter_mut().zip(xc) {
                    *o += x_a * y_b;
                }
            }
        }
    }
}

/// Which triangular solve [`substitute`] makes with `L`.
#[derive(Clone, Copy)]
enum Substitution {
    /// `L⁻¹` from the left, `L⁻ᵀ` from the right.
    Forward,
    /// `L⁻ᵀ` from the left, `L⁻¹` from the right.
    Back,
}

/// `m ← m L⁻ᵀ` (forward) or `m L⁻¹` (back) if `m` is tall (at least as many rows as columns),
/// `L⁻¹ m` or `L⁻ᵀ m` if it is wide, `l` the Cholesky factor of the Gram matrix (`n × n`, `n`
/// the short side of `m`): `K` of the Jacobian and `C` of its derivative (forward), `P` from `K`
/// (back).
fn substitute(l: &DMatrix<f64>, m: &mut DMatrix<f64>, which: Substitution) {
    let (l, n) = (l.as_slice(), l.nrows());
    let tall = m.nrows() >= m.ncols();
    let mv = m.as_mut_slice();
    match (tall, which) {
        (true, Substitution::Forward) => forward_substitute_rows(l, mv, n),
        (true, Substitution::Back) => back_substitute_rows(l, mv, n),
        (false, Substitution::Forward) => {
            mv.chunks_exact_mut(n)
                .for_each(|c| forward_substitute(l, c));
        }
        (false, Substitution::Back) => {
            mv.chunks_exact_mut(n).for_each(|c| back_substitute(l, c));
        }
    }
}

/// The twist `(ω, v)` at `m[o..o + 6]` (a column's block, column-major).
#[inline]
fn twist_at(m: &[f64], o: usize) -> (Vector3<f64>, Vector3<f64>) {
    let t = &m[o..o + 6];
    (
        Vector3::new(t[0], t[1], t[2]),
        Vector3::new(t[3], t[4], t[5]),
    )
}

/// `m[o..o + 6] += scale · t`.
#[inline]
fn add_twist(m: &mut [f64], o: usize, scale: f64, (w, v): (Vector3<f64>, Vector3<f64>)) {
    let t = &mut m[o..o + 6];
    for i in 0..3 {
        t[i] += scale * w[i];
        t[3 + i] += scale * v[i];
    }
}

/// The Lie bracket of two body-axes twists, `[J_n, J_m] = (ω_n × ω_m, ω_n × v_m + v_n × ω_m)`:
/// `∂J_n/∂Γ_m` for a coordinate m nearer the body.
#[inline]
fn lie_bracket(
    (w_n, v_n): (Vector3<f64>, Vector3<f64>),
    (w_m, v_m): (Vector3<f64>, Vector3<f64>),
) -> (Vector3<f64>, Vector3<f64>) {
    (w_n.cross(&w_m), w_n.cross(&v_m) + v_n.cross(&w_m))
}
