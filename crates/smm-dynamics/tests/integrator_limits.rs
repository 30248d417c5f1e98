//! Dormand–Prince ends, with the error that says why, where it used to spin: a step that the
//! error control shrinks below the minimum (accepted steps included), a state equation that
//! turns non-finite (whose NaN error norm left the step size unchanged, rejected for ever), and
//! a caller that asks it to stop between two attempts.

mod common;

use common::{ALL_KINDS, Rng, random_state, random_tree};
use nalgebra::DVector;
use smm_dynamics::{
    DEFAULT_MAX_REJECTED, DormandPrince, DynamicsError, Input, IntegrationError, State, Workspace,
    state_derivative,
};

/// A random tree, a state on it, and its free-response state equation.
fn setup(seed: u64) -> (smm_dynamics::Model, State) {
    let mut rng = Rng::new(seed);
    let model = random_tree(&mut rng, 4, &ALL_KINDS, 5.0);
    let mut ws = Workspace::new(&model);
    let state = random_state(&mut rng, &model, &mut ws);
    (model, state)
}

#[test]
fn a_state_equation_that_turns_nan_ends_the_integration() {
    let (model, mut state) = setup(3);
    let mut ws = Workspace::new(&model);
    let input = Input::zero(&model);
    // Finite up to t = 0.05 s, NaN after (and at a NaN stage), without an error: every step
    // across it is rejected with a NaN error norm.
    let mut f = |t: f64, s: &State, dx: &mut DVector<f64>| -> Result<(), DynamicsError> {
        if t > 0.05 || !s.x.iter().all(|v| v.is_finite()) {
            dx.fill(f64::NAN);
            return Ok(());
        }
        state_derivative(&model, &mut ws, s, &input, dx)
    };
    let mut ode = DormandPrince::new(&model, 1e-9, 1e-12);
    let mut t = 0.0;
    let err = ode
        .advance(&mut f, &mut state, &mut t, 1.0, |_, _| {})
        .unwrap_err();
    println!("{err}; {:?}", ode.stats());
    assert!(
        matches!(
            err,
            IntegrationError::StepTooSmall { .. } | IntegrationError::TooManyRejections { .. }
        ),
        "{err}"
    );
    assert!(
        ode.stats().rejected <= DEFAULT_MAX_REJECTED,
        "{:?}",
        ode.stats()
    );
    assert!(
        t <= 0.05 && t > 0.0,
        "stopped at the last accepted step, t = {t}"
    );
    assert!(
        state.x.iter().all(|v| v.is_finite()),
        "the state is the last good one"
    );
}

#[test]
fn a_step_that_must_stay_below_the_minimum_ends_the_integration_even_when_accepted() {
    let (model, mut state) = setup(5);
    let mut ws = Workspace::new(&model);
    let input = Input::zero(&model);
    let mut f =
        |_: f64, s: &State, dx: &mut DVector<f64>| state_derivative(&model, &mut ws, s, &input, dx);
    // Tight tolerances need steps well below 1e-2 s; a minimum of 1e-2 s refuses them.
    let mut ode = DormandPrince::new(&model, 1e-12, 1e-14);
    ode.h_min = 1e-2;
    let mut t = 0.0;
    let err = ode
        .advance(&mut f, &mut state, &mut t, 1.0, |_, _| {})
        .unwrap_err();
    println!("{err}; {:?}", ode.stats());
    let IntegrationError::StepTooSmall { h, h_min, .. } = err else {
        panic!("{err}");
    };
    assert!(h < h_min && h_min == 1e-2);
    assert!(t < 1.0);
    // Ended after an accepted step, where the minimum used to be checked only on rejections.
    assert_eq!(ode.stats().rejected, 0, "{:?}", ode.stats());
    assert!(ode.stats().accepted >= 1);
}

#[test]
fn stop_ends_the_integration_between_two_attempts_at_the_last_accepted_step() {
    let (model, mut state) = setup(7);
    let mut ws = Workspace::new(&model);
    let input = Input::zero(&model);
    let mut f =
        |_: f64, s: &State, dx: &mut DVector<f64>| state_derivative(&model, &mut ws, s, &input, dx);
    let mut ode = DormandPrince::new(&model, 1e-10, 1e-12);
    let (mut t, mut asked, mut accepted_at) = (0.0, 0, 0.0);
    let err = ode
        .advance_or_stop(
            &mut f,
            &mut state,
            &mut t,
            10.0,
            |t, _| accepted_at = t,
            |_| {
                asked += 1;
                asked > 25
            },
        )
        .unwrap_err();
    assert_eq!(err, IntegrationError::Stopped { t });
    let stats = ode.stats();
    assert_eq!(
        stats.accepted + stats.rejected,
        25,
        "asked before every attempt"
    );
    assert_eq!(t, accepted_at, "the state is the last accepted step's");
    assert!(t > 0.0 && t < 10.0);
}
