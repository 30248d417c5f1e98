//! The few real functions the algebra needs, from `std` or, without it, from `libm`.

#[cfg(feature = "std")]
mod imp {
    #[inline]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        x.sin_cos()
    }
    #[inline]
    pub fn atan2(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
}

#[cfg(all(not(feature = "std"), feature = "libm"))]
mod imp {
    #[inline]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
    #[inline]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        libm::sincos(x)
    }
    #[inline]
    pub fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
}

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("the `dq` crate needs either its `std` feature (default) or its `libm` feature");

pub use imp::{atan2, sin_cos, sqrt};

/// `sin(φ)/φ`, accurate near `φ = 0` (series to φ⁴, whose error is below 1e-17 there).
#[inline]
pub fn sinc(phi: f64) -> f64 {
    if phi.abs() < 1e-4 {
        let p2 = phi * phi;
        1.0 - p2 / 6.0 + p2 * p2 / 120.0
    } else {
        sin_cos(phi).0 / phi
    }
}
