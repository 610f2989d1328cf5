//! Dynamics in real time: the per-pose functions allocate nothing, and `simulate` allocates only
//! at its start, however many samples it integrates.

#[path = "common/alloc.rs"]
mod alloc;
mod common;

use alloc::allocations_in;
use cdpr::presets::{self, Design};
use cdpr::{CableModel, Motion, Robot};
use common::{random_pose, random_robot, Lcg};

fn robots() -> Vec<(Robot, Vec<f64>)> {
    let mut rng = Lcg(29);
    let mut robots: Vec<(Robot, Vec<f64>)> = Motion::ALL
        .into_iter()
        .map(|motion| {
            let robot = random_robot(motion, motion.dof() + 2, &mut rng);
            let q = random_pose(motion, &mut rng);
            (robot, q)
        })
        .collect();
    for design in [Design::Conventional, Design::Reflective] {
        robots.push((presets::seed_planar(design), vec![0.05, 0.3]));
        robots.push((presets::seed_spatial(design), vec![0.05, -0.02, 0.3, 0.1]));
    }
    robots
}

#[test]
fn inverse_and_forward_dynamics_do_not_allocate() {
    for (robot, q) in robots() {
        let (dof, n) = (robot.dof(), robot.n_cables());
        let mut data = robot.data();
        let velocity: Vec<f64> = (0..dof).map(|i| 0.1 * i as f64 - 0.2).collect();
        let acceleration: Vec<f64> = (0..dof).map(|i| 0.3 - 0.1 * i as f64).collect();
        let external: Vec<f64> = (0..dof).map(|i| 0.05 * i as f64).collect();
        let tensions = vec![2.0; n];
        let mut wrench = vec![0.0; dof];
        let mut acc = vec![0.0; dof];
        let nan = vec![f64::NAN; dof];
        let count = allocations_in(|| {
            for model in [CableModel::Point, CableModel::Pulley] {
                robot
                    .required_wrench_mut(&q, &velocity, &acceleration, Some(&external), &mut wrench)
                    .unwrap();
                robot
                    .required_wrench_mut(&q, &velocity, &acceleration, None, &mut wrench)
                    .unwrap();
                robot
                    .forward_dynamics_mut(&q, &velocity, &tensions, model, Some(&external), &mut data, &mut acc)
                    .unwrap();
                // Error paths that carry no message.
                assert!(robot
                    .required_wrench_mut(&nan, &velocity, &acceleration, None, &mut wrench)
                    .is_err());
                assert!(robot
                    .required_wrench_mut(&q, &velocity, &acceleration, None, &mut [])
                    .is_err());
                assert!(robot
                    .forward_dynamics_mut(&q, &nan, &tensions, model, None, &mut data, &mut acc)
                    .is_err());
            }
        });
        assert_eq!(count, 0, "{:?}: {count} allocations", robot.motion());
    }
}

#[test]
fn simulate_allocates_only_at_its_start() {
    for (robot, q0) in robots() {
        let (dof, n) = (robot.dof(), robot.n_cables());
        let v0 = vec![0.0; dof];
        let mut counts = Vec::new();
        for samples in [3, 300] {
            let time: Vec<f64> = (0..samples).map(|k| 1e-3 * k as f64).collect();
            let tensions = vec![1.0; samples * n];
            let (mut q, mut v) = (vec![0.0; samples * dof], vec![0.0; samples * dof]);
            counts.push(allocations_in(|| {
                robot
                    .simulate(&q0, &v0, &time, &tensions, CableModel::Pulley, None, 2, &mut q, &mut v)
                    .unwrap();
            }));
        }
        // One `Data` and one tension row, whatever the number of samples.
        let data = allocations_in(|| drop(robot.data()));
        assert_eq!(counts, [data + 1, data + 1], "{:?}", robot.motion());
    }
}
