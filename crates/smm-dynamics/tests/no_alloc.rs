//! Evaluating kinematics, dynamics, diagnostics and integrator steps allocates nothing once the
//! model's `Workspace` and the integrators exist: a counting global allocator proves it.

mod common;

use common::{ALL_KINDS, Rng, random_input, random_state, random_tree};
use nalgebra::{DMatrix, DVector};
use smm_dynamics::dense::{DenseWorkspace, forward_dynamics_dense};
use smm_dynamics::diagnostics::{
    center_of_mass, constraint_residual, dual_momentum, kinetic_energy,
};
use smm_dynamics::{
    DormandPrince, Rk4, Workspace, body_jacobian, forward_dynamics, forward_kinematics,
    manipulability, project_velocities, state_derivative,
};
use smm_testkit::allocations_in;

#[global_allocator]
static GLOBAL: smm_testkit::Counting = smm_testkit::Counting;

#[test]
fn hot_paths_do_not_allocate() {
    let mut rng = Rng::new(3);
    let model = random_tree(&mut rng, 9, &ALL_KINDS, 50.0);
    let mut ws = Workspace::new(&model);
    let mut dense = DenseWorkspace::new(&model);
    let mut state = random_state(&mut rng, &model, &mut ws);
    let input = random_input(&mut rng, &model);
    let mut x_dot = DVector::zeros(model.state_len());
    let mut jac = DMatrix::zeros(8, model.dof());
    let mut rk4 = Rk4::new(&model);
    let mut dopri = DormandPrince::new(&model, 1e-9, 1e-12);
    let mut f_ws = Workspace::new(&model);
    // The sanity check that the counter counts at all.
    assert!(allocations_in(|| drop(vec![1.0_f64; 16])) > 0);

    let counts = [
        (
            "forward_dynamics",
            allocations_in(|| forward_dynamics(&model, &mut ws, &state, &input).unwrap()),
        ),
        (
            "forward_dynamics_dense",
            allocations_in(|| {
                forward_dynamics_dense(&model, &mut ws, &mut dense, &state, &input).unwrap()
            }),
        ),
        (
            "state_derivative",
            allocations_in(|| {
                state_derivative(&model, &mut ws, &state, &input, &mut x_dot).unwrap()
            }),
        ),
        (
            "diagnostics",
            allocations_in(|| {
                forward_kinematics(&model, &mut ws, &state);
                let _ = (
                    kinetic_energy(&model, &state),
                    dual_momentum(&model, &ws, &state),
                    center_of_mass(&model, &ws),
                );
                let _ = constraint_residual(&model, &mut ws, &state);
            }),
        ),
        (
            "jacobian and manipulability",
            allocations_in(|| {
                forward_kinematics(&model, &mut ws, &state);
                body_jacobian(&model, &ws, state.gamma(), model.n_bodies() - 1, &mut jac);
                let _ = manipulability(&jac);
            }),
        ),
        (
            "project_velocities",
            allocations_in(|| project_velocities(&model, &mut ws, &mut state)),
        ),
        (
            "rk4 step",
            allocations_in(|| {
                rk4.step(
                    |_, s, dx| state_derivative(&model, &mut f_ws, s, &input, dx),
                    &mut state,
                    0.0,
                    1e-3,
                )
                .unwrap()
            }),
        ),
        (
            "dormand-prince advance",
            allocations_in(|| {
                let mut t = 0.0;
                dopri
                    .advance(
                        |_, s, dx| state_derivative(&model, &mut f_ws, s, &input, dx),
                        &mut state,
                        &mut t,
                        0.05,
                        |_, _| {},
                    )
                    .unwrap()
            }),
        ),
    ];
    for (what, n) in counts {
        assert_eq!(n, 0, "{what} allocated {n} times");
    }
}
