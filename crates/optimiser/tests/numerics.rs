//! The numerics against independent computations: the Robotics Toolbox cost's analytic
//! gradient against central differences.

use kinematics::{preset, Matrix6xX};
use optimiser::numerics::toolbox_cost::PoseCost;

/// `PoseCost::value_and_gradient` against central differences of `PoseCost::at_pose` through
/// FK, on the thesis's UR5e and on the Panda (7 joints), at configurations away from the target.
#[test]
fn toolbox_cost_gradient_matches_central_differences() {
    for name in ["ur5e-thesis", "panda"] {
        let chain = preset::load(name).unwrap();
        let n = chain.dof();
        let target_q: Vec<f64> = (0..n).map(|i| 0.3 - 0.17 * i as f64).collect();
        let cost = PoseCost::new(chain.fk(&target_q).unwrap(), chain.toolbox_reach());
        let mut jac = Matrix6xX::zeros(n);
        let mut grad = vec![0.0; n];
        for shift in [0.05, 0.4, 1.1] {
            let q: Vec<f64> = target_q
                .iter()
                .enumerate()
                .map(|(i, v)| v + shift * ((i as f64) * 1.3).sin())
                .collect();
            let value = cost
                .value_and_gradient(&chain, &q, &mut jac, &mut grad)
                .unwrap();
            assert!((value - cost.at_pose(&chain.fk(&q).unwrap())).abs() < 1e-14);
            let h = 1e-6;
            for i in 0..n {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let fd = (cost.at_pose(&chain.fk(&qp).unwrap())
                    - cost.at_pose(&chain.fk(&qm).unwrap()))
                    / (2.0 * h);
                assert!(
                    (fd - grad[i]).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{name}, shift {shift}, joint {i}: analytic {} vs central difference {fd}",
                    grad[i]
                );
            }
        }
    }
}
