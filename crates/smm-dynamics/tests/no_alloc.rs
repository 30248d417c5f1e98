//! Evaluating kinematics, dynamics, diagnostics and integrator steps allocates nothing once the
//! model's `Workspace` and the integrators exist: a counting global allocator proves it.

mod common;

use common::{ALL_KINDS, Rng, random_builder, random_input, random_state, random_tree};
use nalgebra::{DMatrix, DVector};
use smm_dynamics::dense::{DenseWorkspace, forward_dynamics_dense};
use smm_dynamics::diagnostics::{
    center_of_mass, constraint_residual, dual_momentum, kinetic_energy,
};
use smm_dynamics::tree::{TreeWorkspace, forward_dynamics_tree};
use smm_dynamics::{
    CouplingSpec, DormandPrince, Rk4, Terms, UnitInput, Workspace, body_jacobian, factorize,
    forward_dynamics, forward_kinematics, generalized_forces, generalized_jacobian,
    inverse_dynamics, joint_reactions, manipulability, mass_matrix, momentum_matrix,
    nonlinear_effects, project_velocities, solve, solve_unit, state_derivative,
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
    let mut tree = TreeWorkspace::new(&model);
    let mut reactions = vec![0.0; model.n_reactions()];
    let nv = 6 + model.dof();
    let (mut mass, mut momentum) = (DMatrix::zeros(nv, nv), DMatrix::zeros(6, nv));
    let (mut effects, mut generalized) = (DVector::zeros(nv), DVector::zeros(nv));
    let mut gen_jac = DMatrix::zeros(6, model.dof());
    let (mut tau, gamma_ddot) = (vec![0.0; model.dof()], vec![0.1; model.dof()]);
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
            "factorize and solve",
            allocations_in(|| {
                factorize(&model, &mut ws, &state).unwrap();
                solve(&model, &mut ws, &state, &input, Terms::InputOnly).unwrap();
            }),
        ),
        (
            "solve_unit",
            allocations_in(|| {
                solve_unit(&model, &mut ws, &state, UnitInput::Actuation(0)).unwrap();
                solve_unit(&model, &mut ws, &state, UnitInput::BaseWrench(5)).unwrap();
            }),
        ),
        (
            "joint_reactions",
            allocations_in(|| joint_reactions(&model, &ws, &mut reactions).unwrap()),
        ),
        (
            "inverse_dynamics",
            allocations_in(|| {
                inverse_dynamics(
                    &model,
                    &mut ws,
                    &state,
                    &dq::DualQuaternion::ZERO,
                    &gamma_ddot,
                    &input.body_wrenches,
                    &mut tau,
                )
                .unwrap();
            }),
        ),
        (
            "mass matrix, nonlinear effects, generalized forces",
            allocations_in(|| {
                mass_matrix(&model, &mut ws, &state, &mut mass).unwrap();
                nonlinear_effects(&model, &mut ws, &state, &input.body_wrenches, &mut effects)
                    .unwrap();
                generalized_forces(&model, &state, &input, &mut generalized).unwrap();
            }),
        ),
        (
            "momentum matrix and generalized Jacobian",
            allocations_in(|| {
                momentum_matrix(&model, &mut ws, &state, &mut momentum).unwrap();
                generalized_jacobian(&model, &mut ws, &state, 2, &mut gen_jac).unwrap();
            }),
        ),
        (
            "forward_dynamics_tree",
            allocations_in(|| {
                forward_dynamics_tree(&model, &mut ws, &mut tree, &state, &input).unwrap()
            }),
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

#[test]
fn coupled_dynamics_do_not_allocate() {
    let mut rng = Rng::new(5);
    let mut builder = random_builder(&mut rng, 9, &ALL_KINDS, 50.0, false);
    // Joint kinds cycle R, P, S, C, U: j1, j6 revolute, j2, j7 prismatic.
    for (follower, leader) in [("j6", "j1"), ("j7", "j2")] {
        builder.couple(CouplingSpec {
            follower: follower.into(),
            leader: leader.into(),
            multiplier: -0.7,
            offset: 0.1,
        });
    }
    let model = builder.build().unwrap();
    let mut ws = Workspace::new(&model);
    let state = random_state(&mut rng, &model, &mut ws);
    let input = random_input(&mut rng, &model);
    let mut x_dot = DVector::zeros(model.state_len());
    let mut reactions = vec![0.0; model.n_reactions()];
    let n = allocations_in(|| {
        state_derivative(&model, &mut ws, &state, &input, &mut x_dot).unwrap();
        joint_reactions(&model, &ws, &mut reactions).unwrap();
        factorize(&model, &mut ws, &state).unwrap();
        solve(&model, &mut ws, &state, &input, Terms::InputOnly).unwrap();
    });
    assert_eq!(ws.coupling_forces().len(), 2);
    assert_eq!(n, 0, "coupled dynamics allocated {n} times");
}
