//! Joint-space stabilization (3.75)–(3.82) on the thesis model: from a perturbed start the arm
//! returns to Table 5.5's configuration with Table 5.17's gains, the controller running at
//! 1 kHz in a `ClosedLoop`, its command held between samples (zero-order hold), and the
//! Lyapunov function (3.75) falls as (3.78) says. Feedback linearization makes each controlled joint obey
//! `K_v ë + K_s ė + K_p e = 0` exactly: with all gains 5, `ë + ė + e = 0`, whose solution from
//! rest is `e₀ e^{−t/2} (cos ω t + sin ω t / (2ω))`, `ω = √3/2`.

mod common;

use nalgebra::DVector;
use smm_control::settings::StabilizerSettings;
use smm_control::{ClosedLoop, Integrator, JointStabilizer};

#[test]
fn arm_returns_to_its_configuration() {
    let (model, gamma0, mut state) = common::ur10e_at_rest();
    // The six revolute joints (Γ indices 1..=6) are actuated and controlled; the rail is free.
    let arm: Vec<usize> = (1..7).collect();
    let target = DVector::from_iterator(6, arm.iter().map(|&k| gamma0[k]));
    let settings = StabilizerSettings {
        actuated: arm.clone(),
        target: target.iter().copied().collect(),
        kp: 5.0,
        kv: 5.0,
        ks: 5.0,
    };
    let controller = JointStabilizer::from_settings(&model, &settings).unwrap();

    for (n, &k) in arm.iter().enumerate() {
        state.gamma_mut()[k] += 0.05 * (n as f64 + 1.0) * if n % 2 == 0 { 1.0 } else { -1.0 };
    }
    let (dt, steps) = (1e-3, 30_000);
    let e0: Vec<f64> = arm
        .iter()
        .enumerate()
        .map(|(r, &k)| state.gamma()[k] - target[r])
        .collect();
    let mut closed_loop = ClosedLoop::new(model, state, Integrator::Rk4 { step: dt })
        .with_controller(Box::new(controller), 1.0 / dt)
        .unwrap();
    let mut worst_shape: f64 = 0.0;
    let mut v_start = None;
    let mut v_prev = f64::INFINITY;
    let mut worst_rise: f64 = 0.0;
    for n in 0..steps {
        assert!(
            closed_loop.control().unwrap(),
            "step {n} is a control instant"
        );
        let state = closed_loop.state();
        let v = closed_loop
            .controller()
            .and_then(|c| c.stabilizer())
            .unwrap()
            .lyapunov(state);
        v_start.get_or_insert(v);
        worst_rise = worst_rise.max(v - v_prev);
        v_prev = v;
        let t = n as f64 * dt;
        if n == 5000 {
            let w = 3f64.sqrt() / 2.0;
            let shape = (-t / 2.0).exp() * ((w * t).cos() + (w * t).sin() / (2.0 * w));
            for (r, &k) in arm.iter().enumerate() {
                worst_shape = worst_shape
                    .max(((state.gamma()[k] - target[r]) - e0[r] * shape).abs() / e0[r].abs());
            }
        }
        let next = closed_loop.next_control_time();
        closed_loop.advance_to(next, &mut |_| false).unwrap();
    }
    let state = closed_loop.state();
    let v0 = v_start.unwrap();
    let error = arm
        .iter()
        .enumerate()
        .map(|(r, &k)| (state.gamma()[k] - target[r]).abs())
        .fold(0.0, f64::max);
    println!(
        "V: {v0:.3e} → {v_prev:.3e}, largest rise between samples {worst_rise:.1e}, \
         off the linear response at t = 5 s by {worst_shape:.1e} of e0, final |Γ − Γ_d| {error:.1e} rad"
    );
    assert!(
        worst_shape < 5e-3,
        "at t = 5 s the errors are {worst_shape:e} of e0 off the linear response"
    );
    assert!(
        error < 1e-6,
        "the arm did not settle: largest error {error:e} rad"
    );
    assert!(v_prev < 1e-10 * v0, "V fell only from {v0:e} to {v_prev:e}");
    assert!(
        worst_rise <= 1e-9 * v0,
        "V rose by {worst_rise:e} between samples"
    );
}
