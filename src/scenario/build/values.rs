//! Numbers, coordinates and poses as a scenario writes them: checked ranges, degrees, unit
//! quaternions, the keys that exclude one another.

use super::*;

pub(super) fn finite(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.invalid(
            &v.span(),
            format!("`{key}` must be a finite number, got {x}"),
        ))
    }
}

pub(super) fn positive(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = finite(v, key, src)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must be positive, got {x}")))
    }
}

pub(super) fn non_negative(v: &Spanned<f64>, key: &str, src: Source<'_>) -> Result<f64> {
    let x = finite(v, key, src)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must not be negative, got {x}")))
    }
}

pub(super) fn opt_positive(
    v: &Option<Spanned<f64>>,
    key: &str,
    default: f64,
    src: Source<'_>,
) -> Result<f64> {
    v.as_ref().map_or(Ok(default), |v| positive(v, key, src))
}

pub(super) fn vector3<const N: usize>(
    v: &Spanned<[f64; N]>,
    key: &str,
    src: Source<'_>,
) -> Result<[f64; N]> {
    let a = *v.get_ref();
    if a.iter().all(|x| x.is_finite()) {
        Ok(a)
    } else {
        Err(src.invalid(&v.span(), format!("`{key}` must hold finite numbers")))
    }
}

pub(super) fn to_vector(a: Vector) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// `period` must be a whole number (≥ 1) of RK4 steps.
pub(super) fn multiple_of_step(
    period: f64,
    step: f64,
    what: &str,
    at: Option<Range<usize>>,
    src: Source<'_>,
) -> Result<()> {
    let n = period / step;
    let whole = n.round();
    if whole >= 1.0 && (n - whole).abs() <= 1e-9 * whole {
        return Ok(());
    }
    Err(src.invalid(
        &at.unwrap_or(0..0),
        format!(
            "the {what} period 1/rate = {period:e} s is not a multiple of the RK4 step {step:e} s \
             ({n} steps); choose a rate whose period is a whole number of steps"
        ),
    ))
}

/// Refuses keys that do not belong to the choice `choice` (e.g. "controller `tracking`").
pub(super) fn refuse(
    keys: &[(&str, Option<Range<usize>>)],
    choice: &str,
    src: Source<'_>,
) -> Result<()> {
    match keys.iter().find_map(|(k, s)| s.clone().map(|s| (k, s))) {
        Some((key, span)) => Err(src.invalid(&span, format!("`{key}` does not apply to {choice}"))),
        None => Ok(()),
    }
}

pub(super) fn span<T>(v: &Option<Spanned<T>>) -> Option<Range<usize>> {
    v.as_ref().map(Spanned::span)
}

/// At most one of two alternative keys.
pub(super) fn one_of<'a, T>(
    a: (&str, &'a Option<Spanned<T>>),
    b: (&str, &'a Option<Spanned<T>>),
    src: Source<'_>,
) -> Result<Option<(&'a Spanned<T>, bool)>> {
    match (a.1, b.1) {
        (Some(_), Some(second)) => Err(src.invalid(
            &second.span(),
            format!("give `{}` or `{}`, not both", a.0, b.0),
        )),
        (Some(x), None) => Ok(Some((x, false))),
        (None, Some(x)) => Ok(Some((x, true))),
        (None, None) => Ok(None),
    }
}

/// For each coordinate of Γ, whether it is an angle (R, S, the θ of C) or a length (P, U, the
/// z of C).
pub(super) fn angular(model: &Model) -> Vec<bool> {
    let mut flags = vec![false; model.dof()];
    for j in model.joints() {
        let kinds: &[bool] = match j.kind {
            JointType::Revolute => &[true],
            JointType::Prismatic => &[false],
            JointType::Spherical => &[true, true, true],
            JointType::Cylindrical => &[true, false],
            JointType::Cartesian => &[false, false, false],
        };
        flags[j.gamma_offset..j.gamma_offset + kinds.len()].copy_from_slice(kinds);
    }
    flags
}

/// D coordinates (or rates) in SI from `values`; `degrees`: the angular ones are in degrees.
pub(super) fn coordinates(
    values: &Spanned<Vec<f64>>,
    key: &str,
    degrees: bool,
    model: &Model,
    src: Source<'_>,
) -> Result<DVector<f64>> {
    let v = values.get_ref();
    let d = model.dof();
    if v.len() != d {
        return Err(src.invalid(
            &values.span(),
            format!(
                "`{key}` has {} value(s), but the model has D = {d} coordinates (joints in Γ \
                 order: {})",
                v.len(),
                quoted(joint_names(model))
            ),
        ));
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(src.invalid(&values.span(), format!("`{key}` must hold finite numbers")));
    }
    let flags = angular(model);
    Ok(DVector::from_iterator(
        d,
        v.iter()
            .zip(flags)
            .map(|(&x, a)| if degrees && a { x.to_radians() } else { x }),
    ))
}

/// Roll, pitch, yaw [deg] → `q = q_z(yaw) q_y(pitch) q_x(roll)` (the 3-2-1 sequence of the S
/// joint, Table 2.6).
pub(super) fn from_rpy_deg(rpy: Vector) -> Quaternion {
    let [roll, pitch, yaw] = rpy.map(f64::to_radians);
    Quaternion::from_axis_angle(Vector3::z(), yaw)
        * Quaternion::from_axis_angle(Vector3::y(), pitch)
        * Quaternion::from_axis_angle(Vector3::x(), roll)
}

/// A unit quaternion `[w, x, y, z]` (normalized when within [`QUATERNION_TOLERANCE`]).
pub(super) fn unit_quaternion(q: &Spanned<Quat>, key: &str, src: Source<'_>) -> Result<Quaternion> {
    let [w, x, y, z] = vector3(q, key, src)?;
    let q_ = Quaternion::new(w, x, y, z);
    let norm = q_.norm();
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(src.invalid(
            &q.span(),
            format!(
                "`{key}` must be a unit quaternion [w, x, y, z] (|q| = {norm}, off by more than \
                 {QUATERNION_TOLERANCE:e}); write it in full precision, e.g. 0.7071067811865476"
            ),
        ));
    }
    Ok(q_.normalize())
}

/// An attitude from `attitude` or `rpy_deg`, if either is given.
pub(super) fn attitude(
    quaternion: &Option<Spanned<Quat>>,
    q_key: &str,
    rpy: &Option<Spanned<Vector>>,
    rpy_key: &str,
    src: Source<'_>,
) -> Result<Option<Quaternion>> {
    if let (Some(_), Some(r)) = (quaternion, rpy) {
        return Err(src.invalid(
            &r.span(),
            format!("give `{q_key}` or `{rpy_key}`, not both"),
        ));
    }
    if let Some(q) = quaternion {
        return unit_quaternion(q, q_key, src).map(Some);
    }
    rpy.as_ref()
        .map(|r| vector3(r, rpy_key, src).map(from_rpy_deg))
        .transpose()
}
