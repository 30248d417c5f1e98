//! The dual adjoint `Ad(g) = [[R, 0], [[t]× R, R]]` of a pose `g = q_r + ε ½ t q_r` (see (2.23),
//! (2.27), (2.32)) kept as its two 3 × 3 blocks, with the products the articulated-body
//! recursions need: a dual velocity or wrench carried by `Ad(g)` or `Ad(g*)`, and an inertia
//! carried by both, `Ad(g) I Ad(g*)`.

use dq::{DualQuaternion, Quaternion};
use nalgebra::{Matrix3, Vector3};

use crate::workspace::{Matrix6, Vector6};

/// `Ad(g)` of a pose `g` by its rotation `R` and translation `t`: `Ad(g) [a; b] =
/// [R a; t × R a + R b]`, and its inverse `Ad(g*) [a; b] = [Rᵀ a; Rᵀ (b − t × a)]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FrameChange {
    rot: Matrix3<f64>,
    t: Vector3<f64>,
}

impl Default for FrameChange {
    fn default() -> Self {
        Self {
            rot: Matrix3::identity(),
            t: Vector3::zeros(),
        }
    }
}

/// The upper and lower 3-vectors of a tilde 6-vector.
#[inline]
fn halves(v: &Vector6) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

#[inline]
fn join(a: Vector3<f64>, b: Vector3<f64>) -> Vector6 {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

impl FrameChange {
    /// The frame change of the pose `g`.
    pub(crate) fn of(g: &DualQuaternion) -> Self {
        Self {
            rot: g.r.to_rotation_matrix(),
            t: g.translation_reference(),
        }
    }

    /// The frame change of `g (cos θ/2 + sin θ/2 k)`, `g` turned about its own z by `θ`:
    /// `R Rz(θ)`, the same `t`.
    #[inline]
    pub(crate) fn turned_about_z(&self, sin: f64, cos: f64) -> Self {
        let (x, y) = (self.rot.column(0), self.rot.column(1));
        let mut rot = self.rot;
        rot.set_column(0, &(x * cos + y * sin));
        rot.set_column(1, &(y * cos - x * sin));
        Self { rot, t: self.t }
    }

    /// The frame change of `g (1 + ε ½ h k)`, `g` moved along its own z by `h`: the same `R`,
    /// `t + h R e_z`.
    #[inline]
    pub(crate) fn moved_along_z(&self, h: f64) -> Self {
        Self {
            rot: self.rot,
            t: self.t + self.rot.column(2) * h,
        }
    }

    /// `Ad(g) v`: for `g = q_{Y/X}`, a dual velocity or wrench in Y (about Y's origin) to X.
    #[inline]
    pub(crate) fn up(&self, v: &Vector6) -> Vector6 {
        let (a, b) = halves(v);
        let ra = self.rot * a;
        join(ra, self.t.cross(&ra) + self.rot * b)
    }

    /// `Ad(g*) v`: from X to Y.
    #[inline]
    pub(crate) fn down(&self, v: &Vector6) -> Vector6 {
        let (a, b) = halves(v);
        join(
            self.rot.tr_mul(&a),
            self.rot.tr_mul(&(b - self.t.cross(&a))),
        )
    }

    /// `out += Ad(g) I Ad(g*)`: an inertia `I` (dual velocity in Y to wrench in Y) added, as
    /// one in X, to `out` ([`Self::fold`]).
    pub(crate) fn fold_into(&self, i: &Matrix6, out: &mut Matrix6) {
        self.fold(i, |r, c, v| out[(r, c)] += v);
    }

    /// `out = start + Ad(g) I Ad(g*)`: [`Self::fold_into`] of an `out` that held `start`,
    /// without copying `start` first ([`Self::fold`]).
    pub(crate) fn fold_onto(&self, i: &Matrix6, start: &Matrix6, out: &mut Matrix6) {
        self.fold(i, |r, c, v| out[(r, c)] = start[(r, c)] + v);
    }

    /// Each entry `(r, c, v)` of `Ad(g) I Ad(g*)` for an inertia `I` (dual velocity in Y to
    /// wrench in Y) carried to X, once each, into `write`. `I = [[A, B], [C, Aᵀ]]` with `B`, `C`
    /// symmetric, as every inertia here is (`P I` is symmetric, `P` the swap of the power
    /// pairing): of `B` and `C` the upper triangles are read, and the lower-right block not at
    /// all. `Ad(g)` is a rotation then a translation, `[[1, 0], [S, 1]] diag(R, R)` with
    /// `S = [t]×`: rotated, `X ↦ R X Rᵀ` block by block; translated, `A' = A − B S`, `B' = B`,
    /// the symmetric `C' = C + S A − Aᵀ S − S B S = C + N + Nᵀ − S (B S)` with `N = S A`, and
    /// the lower-right block `A'ᵀ`.
    #[inline(always)]
    fn fold(&self, i: &Matrix6, mut write: impl FnMut(usize, usize, f64)) {
        let r = &self.rot;
        let a = r * Matrix3::from_fn(|x, y| i[(x, y)]) * r.transpose();
        let b = rotated_symmetric(r, |x, y| i[(x, y + 3)]);
        let c = rotated_symmetric(r, |x, y| i[(x + 3, y)]);
        let t = &self.t;
        // Row k of B S is (row k of B) × t; column k of S M is t × (column k of M).
        let bs = Matrix3::from_rows(&[
            b.row(0).transpose().cross(t).transpose(),
            b.row(1).transpose().cross(t).transpose(),
            b.row(2).transpose().cross(t).transpose(),
        ]);
        let n = Matrix3::from_columns(&[
            t.cross(&a.column(0)),
            t.cross(&a.column(1)),
            t.cross(&a.column(2)),
        ]);
        let sbs = |x: usize, y: usize| {
            let (u, w) = ((x + 1) % 3, (x + 2) % 3);
            t[u] * bs[(w, y)] - t[w] * bs[(u, y)]
        };
        for x in 0..3 {
            for y in 0..3 {
                let a2 = a[(x, y)] - bs[(x, y)];
                write(x, y, a2);
                write(y + 3, x + 3, a2);
                if y >= x {
                    let c2 = c[(x, y)] + n[(x, y)] + n[(y, x)] - sbs(x, y);
                    write(x, y + 3, b[(x, y)]);
                    write(x + 3, y, c2);
                    if y > x {
                        write(y, x + 3, b[(x, y)]);
                        write(y + 3, x, c2);
                    }
                }
            }
        }
    }
}

/// `Ad(q_c)` of a body's constant pose `q_c = q_{o_{i+1}/i}` in its joint's frame, kept as the
/// translation alone when `q_c` does not turn (the thesis's models, whose `q_{o_{i+1}/i}` are
/// translations, Table 5.2, and the centre-of-mass frames of most robot descriptions). Then
/// `Ad(q_c) [a; b] = [a; t × a + b]` and `g q_c = g_r + ε (g_d + g_r ½ t)`: the general forms
/// with their products by the unit rotation left out, the same numbers at a third of the
/// arithmetic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Offset {
    /// `q_c = 1 + ε ½ t`: the translation `t`.
    Translation(Vector3<f64>),
    /// Any other `q_c`, with its frame change.
    Pose(DualQuaternion, FrameChange),
}

impl Offset {
    /// The offset `q_c`.
    pub(crate) fn of(q_c: &DualQuaternion) -> Self {
        if q_c.r == Quaternion::IDENTITY && q_c.d.w == 0.0 {
            Self::Translation(q_c.translation_reference())
        } else {
            Self::Pose(*q_c, FrameChange::of(q_c))
        }
    }

    /// `Ad(q_c) v`, as [`FrameChange::up`].
    #[inline]
    pub(crate) fn up(&self, v: &Vector6) -> Vector6 {
        match self {
            Self::Translation(t) => {
                let (a, b) = halves(v);
                join(a, t.cross(&a) + b)
            }
            Self::Pose(_, x) => x.up(v),
        }
    }

    /// `Ad(q_c*) v`, as [`FrameChange::down`].
    #[inline]
    pub(crate) fn down(&self, v: &Vector6) -> Vector6 {
        match self {
            Self::Translation(t) => {
                let (a, b) = halves(v);
                join(a, b - t.cross(&a))
            }
            Self::Pose(_, x) => x.down(v),
        }
    }

    /// The product `g q_c` (Table 2.4): for a translation, `g_r + ε (g_d + g_r h)` with the pure
    /// `h = ½ t`, whose Hamilton product with `g_r` (Table 2.2) has no scalar part to multiply.
    #[inline]
    pub(crate) fn after(&self, g: &DualQuaternion) -> DualQuaternion {
        match self {
            Self::Translation(t) => {
                let (r, h) = (g.r, *t * 0.5);
                let rh = Quaternion::new(
                    -r.x * h.x - r.y * h.y - r.z * h.z,
                    r.w * h.x + r.y * h.z - r.z * h.y,
                    r.w * h.y - r.x * h.z + r.z * h.x,
                    r.w * h.z + r.x * h.y - r.y * h.x,
                );
                DualQuaternion::new(r, g.d + rh)
            }
            Self::Pose(q_c, _) => *g * *q_c,
        }
    }
}

/// `R X Rᵀ` of a symmetric `X` given by `entry(x, y)` for `y ≥ x` (the upper triangle), in full.
#[inline]
fn rotated_symmetric(r: &Matrix3<f64>, entry: impl Fn(usize, usize) -> f64) -> Matrix3<f64> {
    let x = Matrix3::from_fn(|a, b| entry(a.min(b), a.max(b)));
    let rx = r * x;
    let mut out = Matrix3::zeros();
    for a in 0..3 {
        for b in a..3 {
            let v = rx.row(a).dot(&r.row(b));
            out[(a, b)] = v;
            out[(b, a)] = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::adjoint;

    #[test]
    fn blocks_agree_with_the_adjoint_matrices() {
        let g = DualQuaternion::from_rotation_translation_reference(
            Quaternion::from_axis_angle(Vector3::new(0.3, -0.5, 0.8).normalize(), 1.1),
            Vector3::new(0.4, -1.2, 0.7),
        );
        let (up, down) = (adjoint(&g), adjoint(&g.conj()));
        let x = FrameChange::of(&g);
        let v = Vector6::new(0.1, -0.7, 0.3, 1.5, -0.2, 0.9);
        assert!((x.up(&v) - up * v).norm() < 1e-14);
        assert!((x.down(&v) - down * v).norm() < 1e-14);
        // An inertia: the rows of a symmetric matrix with their halves swapped.
        let sym = Matrix6::from_fn(|r, c| ((r * c + r + c) % 7) as f64 - 3.0);
        let i = Matrix6::from_fn(|r, c| sym[((r + 3) % 6, c)]);
        let mut out = Matrix6::identity();
        x.fold_into(&i, &mut out);
        assert!((out - Matrix6::identity() - up * i * down).norm() < 1e-12);
    }

    /// A translation's offset gives the general frame change's and product's numbers bit for
    /// bit (the products by the unit rotation it leaves out are exact); a turning one is kept
    /// whole.
    #[test]
    fn a_translation_offset_is_the_general_one_exactly() {
        let g = DualQuaternion::from_rotation_translation_reference(
            Quaternion::from_axis_angle(Vector3::new(-0.6, 0.2, 0.7).normalize(), 2.3),
            Vector3::new(-0.3, 0.8, 1.9),
        );
        let v = Vector6::new(0.7, -0.1, 0.4, -1.3, 0.6, 0.2);
        let t = Vector3::new(0.083, -0.0129, 0.2081);
        let q_c = DualQuaternion::from_rotation_translation_local(Quaternion::IDENTITY, t);
        let offset = Offset::of(&q_c);
        assert_eq!(offset, Offset::Translation(t));
        let x = FrameChange::of(&q_c);
        assert_eq!(offset.up(&v), x.up(&v));
        assert_eq!(offset.down(&v), x.down(&v));
        assert_eq!(offset.after(&g), g * q_c);
        let turning = DualQuaternion::from_rotation_translation_local(
            Quaternion::from_axis_angle(Vector3::x(), 0.4),
            t,
        );
        let offset = Offset::of(&turning);
        assert_eq!(offset, Offset::Pose(turning, FrameChange::of(&turning)));
        assert!((offset.up(&v) - adjoint(&turning) * v).norm() < 1e-15);
        assert!((offset.down(&v) - adjoint(&turning.conj()) * v).norm() < 1e-15);
        assert_eq!(offset.after(&g), g * turning);
    }
}
