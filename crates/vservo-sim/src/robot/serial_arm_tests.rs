//! Tests of [`SerialArm`](super::SerialArm): forward kinematics, Jacobians
//! against numerical derivatives, limits and the built-in models.

use super::*;
use approx::assert_relative_eq;
use vservo_core::geometry::{exp_map, log_map};
use vservo_core::testing::Lcg;
use vservo_core::{Screw, ThetaU};

/// A random configuration within the limits (clipped to ±π so that the
/// UR5e samples are spread over one turn).
fn random_q(rng: &mut Lcg, arm: &SerialArm) -> Vec<f64> {
    arm.limits().iter().map(|l| rng.range(l.min.max(-PI), l.max.min(PI))).collect()
}

/// Central difference of the forward kinematics through the log map:
/// column i of e_J_e ≈ log(f_m_e(q − δeᵢ)⁻¹ f_m_e(q + δeᵢ)) / 2δ
/// (second-order accurate). Returns the max abs error over all entries.
fn jacobian_error(arm: &SerialArm, q: &[f64]) -> (f64, f64) {
    let n = arm.n_joints();
    let (f_m_e, fj) = arm.kinematics(q);
    let ej = rotation_twist(&f_m_e.rotation.inverse()) * fj;
    let h = 1e-6;
    let mut err_e: f64 = 0.0;
    let mut err_f: f64 = 0.0;
    for i in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[i] += h;
        qm[i] -= h;
        let tp = arm.fk(&qp).expect("fk");
        let tm = arm.fk(&qm).expect("fk");
        let body = log_map(&(tm.inverse() * tp), 2.0 * h);
        // Independent check of f_J_e: finite difference of the position
        // for the linear rows, f_R_e ω_body for the angular rows.
        let dp = (tp.translation - tm.translation) / (2.0 * h);
        let w_f = f_m_e.rotation * body.fixed_rows::<3>(3).into_owned();
        for r in 0..6 {
            err_e = err_e.max((ej[(r, i)] - body[r]).abs());
        }
        for r in 0..3 {
            err_f = err_f.max((fj[(r, i)] - dp[r]).abs());
            err_f = err_f.max((fj[(3 + r, i)] - w_f[r]).abs());
        }
    }
    (err_e, err_f)
}

#[test]
fn jacobians_match_finite_differences_puma_ur5e() {
    let mut rng = Lcg::new(21);
    let base = Pose::new(Vector3::new(0.3, -0.2, 0.5), ThetaU::new(0.2, -0.1, 0.4));
    for arm in [SerialArm::puma560(), SerialArm::ur5e(), SerialArm::ur5e().with_base(base).expect("base")] {
        let mut worst: (f64, f64) = (0.0, 0.0);
        for _ in 0..150 {
            let q = random_q(&mut rng, &arm);
            let (e, f) = jacobian_error(&arm, &q);
            worst = (worst.0.max(e), worst.1.max(f));
        }
        // Central differences with h = 1e-6 on O(1 m) arms: truncation
        // ~1e-12, rounding ~1e-10.
        assert!(worst.0 < 1e-7 && worst.1 < 1e-7, "{}: {worst:?}", arm.name());
    }
}

/// Random DH tables with 1..=8 joints, revolute and prismatic, random
/// offsets and twists.
#[test]
fn jacobians_match_finite_differences_random_tables() {
    let mut rng = Lcg::new(22);
    let mut worst: (f64, f64) = (0.0, 0.0);
    for case in 0..150 {
        let n = 1 + case % MAX_JOINTS;
        let table: Vec<DhJoint> = (0..n)
            .map(|_| {
                let (a, al, d, th) =
                    (rng.range(-0.5, 0.5), rng.range(-PI, PI), rng.range(-0.5, 0.5), rng.range(-PI, PI));
                if rng.uniform() < 0.3 {
                    DhJoint::prismatic(a, al, th, d).with_limit(JointLimit { min: -0.5, max: 0.5 })
                } else {
                    DhJoint::revolute(a, al, d, th)
                }
            })
            .collect();
        let arm = SerialArm::new("random", &table).expect("valid table");
        let q = random_q(&mut rng, &arm);
        let (e, f) = jacobian_error(&arm, &q);
        worst = (worst.0.max(e), worst.1.max(f));
    }
    assert!(worst.0 < 1e-7 && worst.1 < 1e-7, "{worst:?}");
}

/// The public accessors agree with each other: e_J_e = [[e_R_f,0],[0,e_R_f]] J_g,
/// f_J_e = [[I,[p]×],[0,I]] J_g, c_J = c_V_e e_J_e.
#[test]
fn jacobian_accessors_are_consistent() {
    let mut rng = Lcg::new(23);
    let e_m_c = Pose::new(Vector3::new(0.05, -0.02, 0.1), ThetaU::new(0.0, 0.3, 1.2));
    let mut arm = SerialArm::ur5e().with_camera(e_m_c).expect("camera");
    let (mut fj, mut ej, mut sj, mut cj) =
        (DMatrix::zeros(6, 6), DMatrix::zeros(6, 6), DMatrix::zeros(6, 6), DMatrix::zeros(6, 6));
    for _ in 0..100 {
        let q = random_q(&mut rng, &arm);
        arm.set_joint_positions(&q).expect("in limits");
        arm.geometric_jacobian(&mut fj).expect("shape");
        arm.e_j_e(&mut ej).expect("shape");
        arm.f_j_e(&mut sj).expect("shape");
        arm.camera_jacobian(&mut cj).expect("shape");
        let f_m_e = arm.f_m_e();
        let r = rotation_twist(&f_m_e.rotation.inverse());
        assert_relative_eq!(
            ej,
            DMatrix::from_fn(6, 6, |i, j| (r * fj.fixed_view::<6, 6>(0, 0))[(i, j)]),
            epsilon = 1e-12
        );
        let fjp = padded_of(&fj);
        let s = SerialArm::spatial_from_geometric(&f_m_e, &fjp);
        for c in 0..6 {
            for rr in 0..6 {
                assert_relative_eq!(sj[(rr, c)], s[(rr, c)], epsilon = 1e-12);
            }
        }
        let cj2 = arm.c_v_e() * ej.fixed_view::<6, 6>(0, 0);
        assert_relative_eq!(cj.fixed_view::<6, 6>(0, 0).into_owned(), cj2, epsilon = 1e-12);
        // Camera motion over a small step is exp(c_J q̇ dt) to O(dt²).
        let qd: Vec<f64> = (0..6).map(|_| rng.range(-0.5, 0.5)).collect();
        let before = arm.f_m_c();
        let dt = 1e-4;
        let rep = arm.step(&Command::Joints(&qd), dt).expect("step");
        let predicted = before * exp_map(&rep.applied_camera_screw, dt);
        let d = predicted.inverse() * arm.f_m_c();
        assert!(d.translation.norm() < 1e-7 && d.theta_u().angle() < 1e-7);
    }
}

fn padded_of(m: &DMatrix<f64>) -> PaddedJacobian {
    let mut p = PaddedJacobian::zeros();
    for c in 0..m.ncols() {
        for r in 0..6 {
            p[(r, c)] = m[(r, c)];
        }
    }
    p
}

fn assert_pose(t: &Pose, pos: [f64; 3], rot: [[f64; 3]; 3], tol: f64) {
    for i in 0..3 {
        assert!((t.translation[i] - pos[i]).abs() < tol, "pos {i}: {}", t.translation);
        for (j, expected) in rot[i].iter().enumerate() {
            assert!((t.rotation[(i, j)] - expected).abs() < tol, "rot {i}{j}: {}", t.rotation.matrix());
        }
    }
}

/// Known poses. Puma 560 at qz: identity rotation, p = (a2 + a3, −d3,
/// d4) = (0.4521, −0.15005, 0.4318) (Corke, RVC §7.2). At qn
/// (computed here, agrees with RTB's `p560.fkine(qn)` to its 4 printed
/// digits): p = (0.59630, −0.15005, −0.01435), R = [[0,0,1],[0,1,0],[−1,0,0]].
/// UR5e at q = 0: p = (a2 + a3, −(d4 + d6), d1 − d5) =
/// (−0.8172, −0.2329, 0.0628), R = Rx(π/2).
#[test]
fn forward_kinematics_known_poses() {
    let puma = SerialArm::puma560();
    let t = puma.fk(&SerialArm::PUMA560_QZ).expect("fk");
    assert_pose(&t, [0.4521, -0.15005, 0.4318], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 1e-12);
    let t = puma.fk(&SerialArm::PUMA560_QN).expect("fk");
    let s = FRAC_PI_4.sin();
    // Wrist centre in the arm plane: s (a2 − a3 ± d4); d6 = 0.
    let x = s * (0.4318 - 0.0203 + 0.4318);
    let z = s * (0.4318 - 0.0203 - 0.4318);
    assert_pose(&t, [x, -0.15005, z], [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], 1e-12);
    assert!((x - 0.59630).abs() < 1e-5 && (z + 0.01435).abs() < 1e-5, "{x} {z}");
    // qr: arm straight up: p = (a3, −d3, a2 + d4).
    let t = puma.fk(&SerialArm::PUMA560_QR).expect("fk");
    assert_pose(&t, [0.0203, -0.15005, 0.8636], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 1e-12);
    // q3 = −π is the same configuration as Corke's qn, inside the limits.
    let mut qn = SerialArm::PUMA560_QN;
    let mut arm = puma.clone();
    assert!(matches!(arm.set_joint_positions(&qn), Err(SimError::OutsideJointLimits { joint: 2, .. })));
    qn[2] = -PI;
    arm.set_joint_positions(&qn).expect("in limits");
    let d = arm.f_m_e().inverse() * puma.fk(&SerialArm::PUMA560_QN).expect("fk");
    assert!(d.translation.norm() < 1e-12 && d.theta_u().angle() < 1e-12);

    let ur = SerialArm::ur5e();
    let t = ur.fk(&[0.0; 6]).expect("fk");
    assert_pose(&t, [-0.8172, -0.2329, 0.0628], [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]], 1e-12);
    // UR5e "up" pose q = (0, −π/2, 0, −π/2, 0, 0): arm vertical,
    // p = (0, −(d4 + d6), d1 − a2 − a3 + d5) = (0, −0.2329, 1.0794).
    let t = ur.fk(&[0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0]).expect("fk");
    assert_pose(&t, [0.0, -0.2329, 1.0794], [[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]], 1e-12);
}

#[test]
fn singularities_are_reported() {
    // Puma at qz: wrist singular (q5 = 0 aligns joints 4 and 6).
    let mut puma = SerialArm::puma560();
    assert!(puma.singularity().is_singular());
    assert!(puma.manipulability() < 1e-12);
    let rep = puma.step(&Command::Joints(&[0.0; 6]), 0.01).expect("step");
    assert!(rep.singular);
    let mut qn = SerialArm::PUMA560_QN;
    qn[2] = -PI;
    puma.set_joint_positions(&qn).expect("limits");
    let m = puma.manipulability();
    assert!(!puma.singularity().is_singular(), "{m}");
    // UR5e at zero: shoulder-elbow stretched and q5 = 0 → singular.
    let ur = SerialArm::ur5e();
    assert!(ur.singularity().is_singular());
    let mut ur = ur;
    ur.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4]).expect("limits");
    assert!(!ur.singularity().is_singular(), "{}", ur.manipulability());
    // Manipulability equals √det(J Jᵀ) for a 6-joint arm.
    let mut j = DMatrix::zeros(6, 6);
    ur.e_j_e(&mut j).expect("shape");
    let det = (&j * j.transpose()).determinant().sqrt();
    assert_relative_eq!(ur.manipulability(), det, max_relative = 1e-9);
}

/// Screw commands are realised exactly at regular configurations.
#[test]
fn screw_commands_are_realised() {
    let mut rng = Lcg::new(24);
    let e_m_c = Pose::new(Vector3::new(0.0, 0.05, 0.08), ThetaU::new(0.1, 0.0, 0.0));
    let mut arm = SerialArm::ur5e().with_camera(e_m_c).expect("camera");
    let mut j = DMatrix::zeros(6, 6);
    let mut count = 0;
    while count < 100 {
        let q = random_q(&mut rng, &arm);
        arm.set_joint_positions(&q).expect("limits");
        if arm.manipulability() < 1e-2 {
            continue;
        }
        count += 1;
        let v = Screw::from_fn(|_, _| rng.range(-0.05, 0.05));
        for cmd in [Command::CameraScrew(v), Command::EndEffectorScrew(v), Command::FixedFrameScrew(v)] {
            let mut a = arm.clone();
            let rep = a.step(&cmd, 1e-3).expect("step");
            assert_eq!(rep.saturation, 1.0);
            // The joint velocity applied, recovered from the motion.
            let qd: Vec<f64> = a.joint_positions().iter().zip(&q).map(|(x, y)| (x - y) / 1e-3).collect();
            let realised = match cmd {
                Command::CameraScrew(_) => {
                    arm.camera_jacobian(&mut j).expect("shape");
                    &j * nalgebra::DVector::from_vec(qd)
                }
                Command::EndEffectorScrew(_) => {
                    arm.e_j_e(&mut j).expect("shape");
                    &j * nalgebra::DVector::from_vec(qd)
                }
                _ => {
                    arm.geometric_jacobian(&mut j).expect("shape");
                    &j * nalgebra::DVector::from_vec(qd)
                }
            };
            for r in 0..6 {
                assert!((realised[r] - v[r]).abs() < 1e-9, "{cmd:?}");
            }
            if let Command::CameraScrew(_) = cmd {
                assert_relative_eq!(rep.applied_camera_screw, v, epsilon = 1e-9);
            }
        }
    }
}

/// Integration: joint-space Euler steps with a constant q̇ add up
/// exactly; a joint reaching its limit stops there and is reported.
#[test]
fn integration_and_joint_limits() {
    let mut arm = SerialArm::puma560();
    let qd = [0.1, -0.2, 0.05, 0.3, -0.1, 0.2];
    let mut big = arm.clone();
    for _ in 0..10 {
        let rep = arm.step(&Command::Joints(&qd), 0.01).expect("step");
        assert!(rep.joint_limits.is_empty());
    }
    big.step(&Command::Joints(&qd), 0.1).expect("step");
    for (a, b) in arm.joint_positions().iter().zip(big.joint_positions()) {
        assert_relative_eq!(*a, *b, epsilon = 1e-15);
    }
    // Joint 5 (index 4) has limits ±100°: drive it there.
    let mut arm = SerialArm::puma560();
    let lim = 100f64.to_radians();
    let cmd = [0.0, 0.0, 0.0, 0.1, 1.0, 0.0];
    let mut steps = 0;
    let reached = loop {
        let rep = arm.step(&Command::Joints(&cmd), 0.1).expect("step");
        steps += 1;
        if let Some(j) = rep.joint_limit_reached() {
            break (j, rep);
        }
        assert!(steps < 100);
    };
    assert_eq!(reached.0, 4);
    assert_eq!(reached.1.joint_limits.len(), 1);
    assert_eq!(arm.joint_positions()[4], lim);
    // Still pushing: stays at the limit, reported again, others move.
    let q3 = arm.joint_positions()[3];
    let rep = arm.step(&Command::Joints(&cmd), 0.1).expect("step");
    assert!(rep.joint_limits.contains(4));
    assert_eq!(arm.joint_positions()[4], lim);
    assert_relative_eq!(arm.joint_positions()[3], q3 + 0.01, epsilon = 1e-15);
    // The applied screw only contains the moving joint.
    let mut j = DMatrix::zeros(6, 6);
    let mut before = arm.clone();
    before
        .set_joint_positions(&{
            let mut q = arm.joint_positions().to_vec();
            q[3] = q3;
            q
        })
        .expect("limits");
    before.camera_jacobian(&mut j).expect("shape");
    for r in 0..6 {
        assert_relative_eq!(rep.applied_camera_screw[r], j[(r, 3)] * 0.1, epsilon = 1e-12);
    }
    // Moving away from the limit is allowed.
    let rep = arm.step(&Command::Joints(&[0.0, 0.0, 0.0, 0.0, -1.0, 0.0]), 0.1).expect("step");
    assert!(rep.joint_limits.is_empty());
    assert!(arm.joint_positions()[4] < lim);
}

/// Per-joint velocity bounds scale the whole vector by one factor.
#[test]
fn velocity_saturation_keeps_direction() {
    let mut rng = Lcg::new(25);
    let mut arm = SerialArm::ur5e();
    arm.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4]).expect("limits");
    // Joint 2 at 2π rad/s against a bound of π: factor 1/2.
    let cmd = [1.0, 2.0 * PI, -0.5, 0.0, 0.2, 0.1];
    let mut a = arm.clone();
    let rep = a.step(&Command::Joints(&cmd), 0.01).expect("step");
    assert!(rep.saturated());
    assert_relative_eq!(rep.saturation, 0.5, epsilon = 1e-15);
    for ((q1, q0), c) in a.joint_positions().iter().zip(arm.joint_positions()).zip(cmd) {
        assert_relative_eq!((q1 - q0) / 0.01, 0.5 * c, epsilon = 1e-9);
    }
    for _ in 0..100 {
        let cmd: Vec<f64> = (0..6).map(|_| rng.range(-8.0, 8.0)).collect();
        let mut a = arm.clone();
        let rep = a.step(&Command::Joints(&cmd), 1e-3).expect("step");
        assert!(rep.saturation > 0.0 && rep.saturation <= 1.0);
        let qd: Vec<f64> = a.joint_positions().iter().zip(arm.joint_positions()).map(|(x, y)| (x - y) / 1e-3).collect();
        let peak = qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak <= PI + 1e-9);
        for (v, c) in qd.iter().zip(&cmd) {
            assert!((v - rep.saturation * c).abs() < 1e-9);
        }
    }
}

#[test]
fn bad_input_is_rejected() {
    assert!(matches!(SerialArm::new("x", &[]), Err(SimError::InvalidDh { .. })));
    let j = DhJoint::revolute(0.1, 0.0, 0.0, 0.0);
    assert!(SerialArm::new("x", &[j; MAX_JOINTS + 1]).is_err());
    assert!(SerialArm::new("x", &[j; MAX_JOINTS]).is_ok());
    let mut bad = j;
    bad.a = f64::NAN;
    assert!(matches!(SerialArm::new("x", &[j, bad]), Err(SimError::InvalidDh { joint: 1, .. })));
    let bad = j.with_limit(JointLimit { min: 1.0, max: -1.0 });
    assert!(SerialArm::new("x", &[bad]).is_err());
    let bad = j.with_max_velocity(0.0);
    assert!(SerialArm::new("x", &[bad]).is_err());
    let bad = j.with_max_velocity(f64::NAN);
    assert!(SerialArm::new("x", &[bad]).is_err());
    assert!(SerialArm::new("puma", &SerialArm::puma560_table()).is_ok());
    assert!(SerialArm::new("ur5e", &SerialArm::ur5e_table()).is_ok());
    // Initial q clamped into the limits.
    let p = DhJoint::prismatic(0.0, 0.0, 0.0, 0.0).with_limit(JointLimit { min: 0.1, max: 0.5 });
    let arm = SerialArm::new("p", &[p]).expect("valid");
    assert_eq!(arm.joint_positions(), &[0.1]);

    let mut arm = SerialArm::ur5e();
    let q0 = arm.joint_positions().to_vec();
    assert!(matches!(arm.step(&Command::Joints(&[0.0; 5]), 0.1), Err(SimError::JointCount { .. })));
    assert!(matches!(
        arm.step(&Command::Joints(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]), 0.1),
        Err(SimError::NonFinite { .. })
    ));
    let nan = Screw::new(0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0);
    for cmd in [Command::CameraScrew(nan), Command::EndEffectorScrew(nan), Command::FixedFrameScrew(nan)] {
        assert!(matches!(arm.step(&cmd, 0.1), Err(SimError::NonFinite { .. })));
    }
    assert!(arm.step(&Command::Joints(&[0.0; 6]), f64::NAN).is_err());
    assert!(arm.step(&Command::Joints(&[0.0; 6]), 0.0).is_err());
    assert_eq!(arm.joint_positions(), q0.as_slice());
    assert!(arm.set_joint_positions(&[0.0; 7]).is_err());
    assert!(arm.set_joint_positions(&[7.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(arm.set_joint_positions(&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(arm.fk(&[0.0; 3]).is_err());
    assert!(arm.fk(&[f64::NAN; 6]).is_err());
    assert!(arm.set_max_velocities(&[1.0; 5]).is_err());
    assert!(arm.set_max_velocities(&[1.0, 1.0, 1.0, 1.0, 1.0, -1.0]).is_err());
    assert!(arm.set_max_velocities(&[f64::INFINITY; 6]).is_ok());
    let mut m = DMatrix::zeros(6, 5);
    assert!(matches!(arm.f_j_e(&mut m), Err(SimError::OutputShape { .. })));
    assert!(arm.e_j_e(&mut m).is_err());
    assert!(arm.camera_jacobian(&mut m).is_err());
    let mut badpose = Pose::identity();
    badpose.translation.y = f64::NAN;
    assert!(SerialArm::ur5e().with_camera(badpose).is_err());
    assert!(SerialArm::ur5e().with_base(badpose).is_err());
    assert!(SerialArm::ur5e().with_singularity_threshold(-1.0).is_err());
    // A singular configuration with a screw command does not blow up.
    let mut ur = SerialArm::ur5e();
    let rep = ur.step(&Command::CameraScrew(Screw::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0)), 0.01).expect("step");
    assert!(rep.singular);
    assert!(ur.joint_positions().iter().all(|q| q.is_finite()));
}
