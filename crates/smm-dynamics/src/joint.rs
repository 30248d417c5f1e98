//! Joint types R, P, S, C, U: coordinates (Table 2.6), motion, dual velocity (Table 2.7), screw
//! matrices (Table 2.8), velocity maps and constraint selections (Table 2.9), reaction and
//! actuation wrench maps (Tables 2.10–2.11).
//!
//! Selections `E_π` of the thesis are kept as lists of the 8-vector rows they keep (0-based,
//! layout `[r0, r1, r2, r3, d0, d1, d2, d3]`), never as matrices.

use core::fmt;
use core::str::FromStr;

use dq::{DualQuaternion, Quaternion, Vector8};
use nalgebra::{Matrix3, Vector3};

/// The five joint types of Sec. 2.3.2. Every motion acts in the joint's own frame; single-axis
/// motions act along its Z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointType {
    /// R: rotation `θ` about Z.
    Revolute,
    /// P: translation `z` along Z.
    Prismatic,
    /// S: rotation by the 3-2-1 Euler angles `[φ, θ, ψ]`, `q = q_z(ψ) q_y(θ) q_x(φ)` (Table 2.6).
    Spherical,
    /// C: rotation `θ` about and translation `z` along Z, `Γ = [θ, z]`.
    Cylindrical,
    /// U: the Cartesian joint, translations `[x, y, z]` along the joint's axes.
    Cartesian,
}

impl JointType {
    /// The thesis's letter for the type (Table 2.6).
    pub fn letter(self) -> &'static str {
        match self {
            Self::Revolute => "R",
            Self::Prismatic => "P",
            Self::Spherical => "S",
            Self::Cylindrical => "C",
            Self::Cartesian => "U",
        }
    }

    /// Degrees of freedom `d_i` (Table 2.6).
    pub fn dof(self) -> usize {
        match self {
            Self::Revolute | Self::Prismatic => 1,
            Self::Cylindrical => 2,
            Self::Spherical | Self::Cartesian => 3,
        }
    }

    /// Reaction components `r_i = 6 − d_i` (Sec. 2.3.2).
    pub fn reactions(self) -> usize {
        6 - self.dof()
    }

    /// Rows of `Λ_i` (Table 2.9): the joint dual-velocity components held at zero.
    pub fn constrained_rows(self) -> &'static [usize] {
        match self {
            Self::Revolute => &[1, 2, 5, 6, 7],  // E_145: ω_x, ω_y, v
            Self::Prismatic => &[1, 2, 3, 5, 6], // E_158: ω, v_x, v_y
            Self::Spherical => &[5, 6, 7],       // E_12345: v
            Self::Cylindrical => &[1, 2, 5, 6],  // E_1458: ω_x, ω_y, v_x, v_y
            Self::Cartesian => &[1, 2, 3],       // E_15678: ω
        }
    }

    /// Rows that `V_i` fills (Table 2.10): where the reduced reaction `W̃` sits in `f + ε τ`.
    pub fn reaction_rows(self) -> &'static [usize] {
        match self {
            Self::Revolute => &[1, 2, 3, 5, 6],  // E_158ᵀ: f, τ_x, τ_y
            Self::Prismatic => &[1, 2, 5, 6, 7], // E_145ᵀ: f_x, f_y, τ
            Self::Spherical => &[1, 2, 3],       // E_15678ᵀ: f
            Self::Cylindrical => &[1, 2, 5, 6],  // E_1458ᵀ: f_x, f_y, τ_x, τ_y
            Self::Cartesian => &[5, 6, 7],       // E_12345ᵀ: τ
        }
    }

    /// Rows that `V_act,i` fills (Table 2.11): where the reduced actuation sits in `f + ε τ`.
    /// For C the order is the thesis's `[f_z, τ_z]`, the reverse of `Γ = [θ, z]`.
    pub fn actuation_rows(self) -> &'static [usize] {
        match self {
            Self::Revolute => &[7],        // τ_z
            Self::Prismatic => &[3],       // f_z
            Self::Spherical => &[5, 6, 7], // τ
            Self::Cylindrical => &[3, 7],  // f_z, τ_z
            Self::Cartesian => &[1, 2, 3], // f
        }
    }

    /// The motion `q_{i/o_k}(0)* q_{i/o_k}(Γ)` the coordinates `gamma` produce, in the joint's
    /// own frame (Table 2.6): `q_z(θ)`, a translation `z` along Z, `q_z(ψ) q_y(θ) q_x(φ)`, both
    /// R and P, or a translation `[x, y, z]`.
    pub fn motion(self, gamma: &[f64]) -> DualQuaternion {
        let rot = |axis: Vector3<f64>, angle: f64| Quaternion::from_axis_angle(axis, angle);
        let translate = |r: Vector3<f64>| {
            DualQuaternion::from_rotation_translation_reference(Quaternion::IDENTITY, r)
        };
        match self {
            Self::Revolute => DualQuaternion::new(rot(Vector3::z(), gamma[0]), Quaternion::ZERO),
            Self::Prismatic => translate(Vector3::new(0.0, 0.0, gamma[0])),
            Self::Spherical => DualQuaternion::new(
                rot(Vector3::z(), gamma[2])
                    * rot(Vector3::y(), gamma[1])
                    * rot(Vector3::x(), gamma[0]),
                Quaternion::ZERO,
            ),
            Self::Cylindrical => {
                translate(Vector3::new(0.0, 0.0, gamma[1]))
                    * DualQuaternion::new(rot(Vector3::z(), gamma[0]), Quaternion::ZERO)
            }
            Self::Cartesian => translate(Vector3::new(gamma[0], gamma[1], gamma[2])),
        }
    }

    /// The joint dual velocity `ω^i_{i/o_k} = ζ_i Γ̇` (Tables 2.7–2.8), with `M(φ, θ, ψ)` of
    /// (2.51) for S.
    pub fn dual_velocity(self, gamma: &[f64], gamma_dot: &[f64]) -> DualQuaternion {
        let z = |s: f64| Vector3::new(0.0, 0.0, s);
        match self {
            Self::Revolute => DualQuaternion::pure(z(gamma_dot[0]), Vector3::zeros()),
            Self::Prismatic => DualQuaternion::pure(Vector3::zeros(), z(gamma_dot[0])),
            Self::Spherical => DualQuaternion::pure(
                euler_rate_matrix(gamma) * Vector3::new(gamma_dot[0], gamma_dot[1], gamma_dot[2]),
                Vector3::zeros(),
            ),
            Self::Cylindrical => DualQuaternion::pure(z(gamma_dot[0]), z(gamma_dot[1])),
            Self::Cartesian => DualQuaternion::pure(
                Vector3::zeros(),
                Vector3::new(gamma_dot[0], gamma_dot[1], gamma_dot[2]),
            ),
        }
    }

    /// Column `c` of the screw matrix `ζ_i = ∂ω^i_{i/o_k}/∂Γ̇` (Table 2.8; for S the transpose
    /// printed there is a misprint: ζ_S is 8×3).
    pub fn screw_column(self, gamma: &[f64], c: usize) -> Vector8 {
        let mut unit = [0.0; 3];
        unit[c] = 1.0;
        self.dual_velocity(gamma, &unit[..self.dof()]).to_vec8()
    }

    /// Joint rates `Γ̇ = L_{J_i} ω^i_{i/o_k}` (Table 2.9, (2.58)), with `L(φ, θ, ψ)` of (2.59)
    /// for S, written into `out` (length `d_i`).
    pub fn rates(self, gamma: &[f64], w: &DualQuaternion, out: &mut [f64]) {
        match self {
            Self::Revolute => out[0] = w.r.z,
            Self::Prismatic => out[0] = w.d.z,
            Self::Spherical => {
                let rates = euler_rate_inverse(gamma) * w.r.vector();
                out.copy_from_slice(rates.as_slice());
            }
            Self::Cylindrical => {
                out[0] = w.r.z;
                out[1] = w.d.z;
            }
            Self::Cartesian => out.copy_from_slice(w.d.vector().as_slice()),
        }
    }

    /// `L̇ ω`: the rate of change of the map of [`Self::rates`] along the motion, nonzero only
    /// for S, where `L(φ, θ)` of (2.59) depends on the angles. Used for `Γ̈`.
    pub fn rates_derivative(
        self,
        gamma: &[f64],
        gamma_dot: &[f64],
        w: &DualQuaternion,
        out: &mut [f64],
    ) {
        out.fill(0.0);
        if self == Self::Spherical {
            let (phi, theta) = (gamma[0], gamma[1]);
            let (dphi, dtheta) = (gamma_dot[0], gamma_dot[1]);
            let (sp, cp) = phi.sin_cos();
            let (tt, ct) = (theta.tan(), theta.cos());
            let sec2 = 1.0 / (ct * ct);
            // ∂L/∂φ φ̇ + ∂L/∂θ θ̇, entry by entry of (2.59).
            let l_dot = Matrix3::new(
                0.0,
                cp * tt * dphi + sp * sec2 * dtheta,
                -sp * tt * dphi + cp * sec2 * dtheta,
                0.0,
                -sp * dphi,
                -cp * dphi,
                0.0,
                cp / ct * dphi + sp * tt / ct * dtheta,
                -sp / ct * dphi + cp * tt / ct * dtheta,
            );
            out.copy_from_slice((l_dot * w.r.vector()).as_slice());
        }
    }
}

/// `M(φ, θ, ψ)` of (2.51): body rates of the 3-2-1 sequence from `[φ̇, θ̇, ψ̇]`.
pub fn euler_rate_matrix(gamma: &[f64]) -> Matrix3<f64> {
    let (sp, cp) = gamma[0].sin_cos();
    let (st, ct) = gamma[1].sin_cos();
    Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp)
}

/// `L(φ, θ, ψ) = M⁻¹` of (2.59); singular at `θ = ±π/2` (gimbal lock).
pub fn euler_rate_inverse(gamma: &[f64]) -> Matrix3<f64> {
    let (sp, cp) = gamma[0].sin_cos();
    let (tt, ct) = (gamma[1].tan(), gamma[1].cos());
    Matrix3::new(1.0, tt * sp, cp * tt, 0.0, cp, -sp, 0.0, sp / ct, cp / ct)
}

impl fmt::Display for JointType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.letter())
    }
}

/// A joint type letter the thesis does not define.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownJointType(pub String);

impl fmt::Display for UnknownJointType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown joint type `{}`: expected one of R, P, S, C, U",
            self.0
        )
    }
}

impl std::error::Error for UnknownJointType {}

impl FromStr for JointType {
    type Err = UnknownJointType;

    /// Parses the thesis's letter (Table 2.6).
    fn from_str(s: &str) -> Result<Self, UnknownJointType> {
        match s {
            "R" => Ok(Self::Revolute),
            "P" => Ok(Self::Prismatic),
            "S" => Ok(Self::Spherical),
            "C" => Ok(Self::Cylindrical),
            "U" => Ok(Self::Cartesian),
            other => Err(UnknownJointType(other.to_owned())),
        }
    }
}
