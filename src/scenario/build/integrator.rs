//! `[integrator]`: RK4 or Dormand–Prince and their settings.

use super::*;

pub(super) fn integrator(t: Option<&IntegratorToml>, src: Source<'_>) -> Result<Integrator> {
    let Some(t) = t else {
        return Ok(Integrator::Rk4 { step: DEFAULT_STEP });
    };
    let method = t.method.as_ref().map_or(Method::Rk4, |m| *m.get_ref());
    match method {
        Method::Rk4 => {
            refuse(
                &[("rtol", span(&t.rtol)), ("atol", span(&t.atol))],
                "method `rk4` (a fixed step: give `step`)",
                src,
            )?;
            Ok(Integrator::Rk4 {
                step: opt_positive(&t.step, "step", DEFAULT_STEP, src)?,
            })
        }
        Method::Dopri => {
            refuse(
                &[("step", span(&t.step))],
                "method `dopri` (an adaptive step: give `rtol` and `atol`)",
                src,
            )?;
            let rtol = opt_positive(&t.rtol, "rtol", DEFAULT_RTOL, src)?;
            let atol = t
                .atol
                .as_ref()
                .map_or(Ok(DEFAULT_ATOL), |a| non_negative(a, "atol", src))?;
            Ok(Integrator::DormandPrince { rtol, atol })
        }
    }
}
