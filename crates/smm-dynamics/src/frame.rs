//! The dual adjoint `Ad(g) = [[R, 0], [[t]× R, R]]` of a pose `g = q_r + ε ½ t q_r` (see (2.23),
//! (2.27), (2.32)) kept as its two 3 × 3 blocks, with the products the articulated-body
//! recursions need: a dual velocity or wrench carried by `Ad(g)` or `Ad(g*)`, and an inertia
//! carried by both, `Ad(g) I Ad(g*)`.

use dq::DualQuaternion;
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
    pub(crate) fn turned_about_z(&self, sin: f64, cos: f64) -> Self {
        let (x, y) = (self.rot.column(0), self.rot.column(1));
        let mut rot = self.rot;
        rot.set_column(0, &(x * cos + y * sin));
        rot.set_column(1, &(y * cos - x * sin));
        Self { rot, t: self.t }
    }

    /// The frame change of `g (1 + ε ½ h k)`, `g` moved along its own z by `h`: the same `R`,
    /// `t + h R e_z`.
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
    /// one in X, to `out`. `I = [[A, B], [C, Aᵀ]]` with `B`, `C` symmetric, as every inertia
    /// here is (`P I` is symmetric, `P` the swap of the power pairing): of `B` and `C` the upper
    /// triangles are read, and the lower-right block not at all. `Ad(g)` is a rotation then a
    /// translation, `[[1, 0], [S, 1]] diag(R, R)` with `S = [t]×`: rotated, `X ↦ R X Rᵀ` block
    /// by block; translated, `A' = A − B S`, `B' = B`, the symmetric
    /// `C' = C + S A − Aᵀ S − S B S = C + N + Nᵀ − S (B S)` with `N = S A`, and the lower-right
    /// block `A'ᵀ`.
    pub(crate) fn fold_into(&self, i: &Matrix6, out: &mut Matrix6) {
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
                out[(x, y)] += a2;
                out[(y + 3, x + 3)] += a2;
                if y >= x {
                    let c2 = c[(x, y)] + n[(x, y)] + n[(y, x)] - sbs(x, y);
                    out[(x, y + 3)] += b[(x, y)];
                    out[(x + 3, y)] += c2;
                    if y > x {
                        out[(y, x + 3)] += b[(x, y)];
                        out[(y + 3, x)] += c2;
                    }
                }
            }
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
    use dq::Quaternion;
    use nalgebra::Vector3;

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
}
