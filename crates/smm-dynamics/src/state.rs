//! The state `x = [q_{o_1/I}, Γ, 𝒴]` of (2.97) and the inputs `u`, `w` of (2.98)–(2.99).

use dq::{DualQuaternion, Quaternion};
use nalgebra::DVector;

use crate::Model;
use crate::error::DynamicsError;

/// How far from the unit set a pose may be (in [`unit_deviation`]) where one is required — a
/// state's base pose, a reference pose, a scenario's attitude — before it is refused; within
/// it, the pose is projected onto the unit set.
pub const POSE_TOLERANCE: f64 = 1e-6;

/// How far `q` is from the unit set: the larger of `|‖q_r‖ − 1|` and `|q_r · q_d|`, the two
/// constraints under (2.25); NaN if `q` has a NaN entry.
pub fn unit_deviation(q: &DualQuaternion) -> f64 {
    let (norm, dot) = ((q.r.norm() - 1.0).abs(), q.r.dot(&q.d).abs());
    if norm.is_nan() || dot.is_nan() {
        f64::NAN
    } else {
        norm.max(dot)
    }
}

/// The state (2.97) as one vector, `[q_{o_1/I} (8), Γ (D), 𝒴 (8N)]`: the base pose, the joint
/// coordinates and every body's dual velocity `ω^{o_i}_{o_i/I} = ω + ε v` in its own axes.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// The packed vector.
    pub x: DVector<f64>,
    dof: usize,
}

impl State {
    /// The model at rest, base at the inertial origin, all coordinates zero.
    pub fn new(model: &Model) -> Self {
        let mut s = Self {
            x: DVector::zeros(model.state_len()),
            dof: model.dof(),
        };
        s.set_q_base(&DualQuaternion::IDENTITY);
        s
    }

    /// The state of `model` with the packed vector `x`: refused if `x` does not have the
    /// model's length `8 + D + 8N` or has a NaN or infinite entry.
    pub fn from_slice(model: &Model, x: &[f64]) -> Result<Self, DynamicsError> {
        Self::from_vec(model, x.to_vec())
    }

    /// [`Self::from_slice`] taking the entries' vector itself (no copy).
    pub fn from_vec(model: &Model, x: Vec<f64>) -> Result<Self, DynamicsError> {
        if x.len() != model.state_len() {
            return Err(DynamicsError::Length {
                what: "state",
                got: x.len(),
                expected: model.state_len(),
            });
        }
        let s = Self {
            x: DVector::from_vec(x),
            dof: model.dof(),
        };
        s.check_finite()?;
        Ok(s)
    }

    /// Refuses a state with a NaN or infinite entry. No allocation.
    pub fn check_finite(&self) -> Result<(), DynamicsError> {
        if all_finite(self.x.as_slice()) {
            Ok(())
        } else {
            Err(DynamicsError::NonFinite { what: "state" })
        }
    }

    /// Refuses a base pose farther than [`POSE_TOLERANCE`] from the unit set (or non-finite),
    /// which whatever reads the bodies' inertial poses needs. The dynamics themselves do not:
    /// an integrator's intermediate stages leave the unit set. No allocation.
    pub fn check_base_pose(&self) -> Result<(), DynamicsError> {
        let deviation = unit_deviation(&self.q_base());
        if deviation <= POSE_TOLERANCE {
            Ok(())
        } else {
            Err(DynamicsError::NotUnit {
                what: "the state's base pose",
                deviation,
            })
        }
    }

    /// Joint degrees of freedom `D` of the model this state belongs to.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of bodies `N` of the model this state belongs to.
    pub fn n_bodies(&self) -> usize {
        (self.x.len() - 8 - self.dof) / 8
    }

    /// The base pose `q_{o_1/I}`.
    pub fn q_base(&self) -> DualQuaternion {
        self.dual_quaternion_at(0)
    }

    /// Sets the base pose.
    pub fn set_q_base(&mut self, q: &DualQuaternion) {
        self.x.fixed_rows_mut::<8>(0).copy_from(&q.to_vec8());
    }

    /// The joint coordinates `Γ` (2.36).
    pub fn gamma(&self) -> &[f64] {
        &self.x.as_slice()[8..8 + self.dof]
    }

    /// The joint coordinates `Γ`, writable.
    pub fn gamma_mut(&mut self) -> &mut [f64] {
        &mut self.x.as_mut_slice()[8..8 + self.dof]
    }

    /// Body `i`'s dual velocity `ω^{o_i}_{o_i/I}` (an entry of 𝒴, (2.35)).
    pub fn y(&self, i: usize) -> DualQuaternion {
        self.dual_quaternion_at(8 + self.dof + 8 * i)
    }

    /// The dual quaternion of entries `k..k + 8` of `x` (read in place: a view's `into_owned`
    /// is a call per read).
    fn dual_quaternion_at(&self, k: usize) -> DualQuaternion {
        let v = &self.x.as_slice()[k..k + 8];
        DualQuaternion::new(
            Quaternion::new(v[0], v[1], v[2], v[3]),
            Quaternion::new(v[4], v[5], v[6], v[7]),
        )
    }

    /// Sets body `i`'s dual velocity.
    pub fn set_y(&mut self, i: usize, w: &DualQuaternion) {
        let k = 8 + self.dof + 8 * i;
        self.x.fixed_rows_mut::<8>(k).copy_from(&w.to_vec8());
    }

    /// Keeps the base pose on the unit set (the two constraints under (2.25)).
    pub fn normalize_base(&mut self) {
        let q = self.q_base().normalize();
        self.set_q_base(&q);
    }
}

/// The inputs: actuation `u` (2.98) and exogenous body wrenches `w` (2.99).
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// `W^{o_1}_{o_1,act}`: the actuation wrench on the base about its CoM, base axes.
    pub base_wrench: DualQuaternion,
    /// The reduced joint actuations `W̃_act` of Table 2.11, joint after joint (length `D`):
    /// τ_z for R, f_z for P, τ for S, `[f_z, τ_z]` for C, f for U, in joint axes.
    pub joint_actuation: DVector<f64>,
    /// `W^{o_i}_{o_i,non-act}`: exogenous wrenches about each body's CoM, in body axes.
    pub body_wrenches: Vec<DualQuaternion>,
}

impl Input {
    /// No actuation and no exogenous wrench.
    pub fn zero(model: &Model) -> Self {
        Self {
            base_wrench: DualQuaternion::ZERO,
            joint_actuation: DVector::zeros(model.dof()),
            body_wrenches: vec![DualQuaternion::ZERO; model.n_bodies()],
        }
    }
}

/// Whether every entry of `v` is finite: `0 x` is ±0 for a finite `x` and NaN for NaN and
/// ±∞, and a sum of zeros stays zero where a NaN stays NaN. The products go into four running
/// sums, one per lane, with no early exit, so that the loop runs in vector registers without
/// reassociating any sum (the states and inputs checked at every evaluation are short
/// and almost always finite, so an early exit would buy nothing).
pub fn all_finite(v: &[f64]) -> bool {
    let chunks = v.chunks_exact(4);
    let tail = chunks.remainder();
    let mut lanes = [0.0; 4];
    for chunk in chunks {
        for (lane, x) in lanes.iter_mut().zip(chunk) {
            *lane += x * 0.0;
        }
    }
    let total = tail
        .iter()
        .fold(lanes.iter().sum::<f64>(), |sum, x| sum + x * 0.0);
    total == 0.0
}

/// Whether every entry of every wrench (or dual velocity) of `v` is finite, by the sums of
/// [`all_finite`], one lane per entry of a dual quaternion.
pub(crate) fn all_finite_dq(v: &[DualQuaternion]) -> bool {
    let mut lanes = [0.0; 8];
    for w in v {
        let entries = [w.r.w, w.r.x, w.r.y, w.r.z, w.d.w, w.d.x, w.d.y, w.d.z];
        for (lane, x) in lanes.iter_mut().zip(entries) {
            *lane += x * 0.0;
        }
    }
    lanes.iter().sum::<f64>() == 0.0
}

#[cfg(test)]
mod tests {
    use super::{all_finite, all_finite_dq};
    use dq::DualQuaternion;
    use nalgebra::Vector3;

    /// Every length up to 11 (the vector loop and its tail), one entry of every kind at every
    /// position among finite extremes: the one-pass check agrees with `f64::is_finite`.
    #[test]
    fn all_finite_agrees_with_is_finite_everywhere() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
        ];
        let any = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -f64::NAN,
            0.0,
            f64::MAX,
        ];
        for len in 0..12 {
            let base: Vec<f64> = (0..len).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&base), "{base:?}");
            for k in 0..len {
                for x in any {
                    let mut v = base.clone();
                    v[k] = x;
                    assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()), "{v:?}");
                }
            }
        }
    }

    /// Each of the eight entries of any of three dual quaternions made NaN or infinite: the
    /// lane sums agree with `DualQuaternion::is_finite` (and finite extremes pass).
    #[test]
    fn all_finite_dq_agrees_with_is_finite_everywhere() {
        let w = DualQuaternion::pure(
            Vector3::new(f64::MAX, -0.0, 5e-324),
            Vector3::new(1.0, f64::MIN, 2.0),
        );
        let base = [w, DualQuaternion::IDENTITY, -w];
        assert!(all_finite_dq(&base) && all_finite_dq(&[]));
        for k in 0..3 {
            for entry in 0..8 {
                for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut v = base;
                    let mut e = v[k].to_vec8();
                    e[entry] = x;
                    v[k] = DualQuaternion::from_vec8(&e);
                    assert!(!all_finite_dq(&v) && !v[k].is_finite(), "{v:?}");
                }
            }
        }
    }
}
