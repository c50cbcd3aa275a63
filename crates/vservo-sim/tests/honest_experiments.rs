//! Issue 10, "Honest experiments": a setting either acts on every feature
//! or is refused. Pixel noise and a coarse calibration reach lines and
//! ellipses (sampled along the image primitive, perturbed, fitted back),
//! and to sphere (outline ellipse) and cylinder (limb lines) features.

use vservo_sim::{
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn text(name: &str) -> String {
    builtin::get(name).unwrap_or_else(|| panic!("{name} is built in")).text.to_string()
}

fn run(text: &str) -> RunResult {
    let s = Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"))
}

/// The error norms of a run, row by row.
fn norms(r: &RunResult) -> Vec<f64> {
    r.recording.as_ref().expect("recorded").rows().iter().map(|row| row.e_norm).collect()
}

fn with_noise(base: &str, noise: &str) -> String {
    // a looser stop: with noise ‖e‖ has a floor
    base.replace("stop_error = 1e-6", "stop_error = 1e-3") + "\n[noise]\nseed = 7\n" + noise + "\n"
}

#[test]
fn pixel_noise_and_coarse_intrinsics_reach_line_features() {
    let base = text("lines");
    let exact = run(&with_noise(&base, "pixel_sigma = 0.0"));
    let noisy = run(&with_noise(&base, "pixel_sigma = 1.0"));
    let coarse = run(&with_noise(&base, "estimated_camera = { px = 880.0, py = 720.0, u0 = 330.0, v0 = 232.0 }"));
    for r in [&exact, &noisy, &coarse] {
        assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    }
    // σ = 0 is the exact path bit for bit; σ = 1 px and a coarse
    // calibration change the runs (they were bit-identical before)
    let plain = run(&base.replace("stop_error = 1e-6", "stop_error = 1e-3"));
    assert_eq!(norms(&exact), norms(&plain));
    assert_ne!(norms(&noisy), norms(&exact));
    assert_ne!(norms(&coarse), norms(&exact));
    // the noise is of the size of a pixel: the first error moves by about
    // 1 px / 800 px per component, not more than a few times that
    let d = (norms(&noisy)[0] - norms(&exact)[0]).abs();
    println!("first ‖e‖ moved by {d:.2e} with 1 px of noise");
    assert!(d > 1e-6 && d < 1e-2, "{d}");
}

#[test]
fn pixel_noise_reaches_ellipse_features() {
    let base = text("ellipse-circle");
    let exact = run(&with_noise(&base, "pixel_sigma = 0.0"));
    let noisy = run(&with_noise(&base, "pixel_sigma = 0.5"));
    assert_eq!(noisy.outcome, Outcome::Converged, "{}", noisy.message);
    assert_ne!(norms(&noisy), norms(&exact));
}

/// A free camera servoing on the limbs of a vertical cylinder (4 dof).
const CYLINDER: &str = r#"
name = "cylinder"
dt = 0.04
max_iterations = 1500
stop_error = 1e-3

[camera]
model = "pinhole"
px = 800.0
py = 800.0
u0 = 320.0
v0 = 240.0
width = 640
height = 480

[robot]
kind = "free-camera"

[initial]
t = [0.08, 0.02, 1.0]
tu_deg = [5.0, -5.0, 15.0]

[desired]
t = [0.0, 0.0, 0.6]
tu_deg = [0.0, 0.0, 0.0]

[[target]]
kind = "cylinder"
center = [0.0, 0.0, 0.0]
direction = [0.0, 1.0, 0.0]
radius = 0.05

[[feature]]
kind = "cylinder"

[control]
gain = 0.5
"#;

/// Distance (m) and angle (deg) between two poses.
fn pose_gap(a: &vservo_core::Pose, b: &vservo_core::Pose) -> (f64, f64) {
    let d = a.inverse() * *b;
    (d.translation.norm(), d.rotation.angle().to_degrees())
}

const DESIRED_POSE: &str = "[desired]\nt = [0.0, 0.0, 0.6]\ntu_deg = [0.0, 0.0, 0.0]";

/// The scenario with its desired features given as values (computed with
/// the true camera at the desired pose) instead of the desired pose.
fn with_values(base: &str, values: &[f64]) -> String {
    assert!(base.contains(DESIRED_POSE));
    base.replace(DESIRED_POSE, &format!("[desired]\nvalues = {values:?}"))
}

/// Issue 10: pixel noise and a coarse calibration reach the sphere and
/// cylinder features (outline ellipse / limb lines sampled, perturbed and
/// fitted back); they were refused before.
#[test]
fn pixel_noise_and_coarse_intrinsics_reach_sphere_and_cylinder_features() {
    use nalgebra::{Point3, Vector3};
    use vservo_core::{
        Pose,
        feature::{CylinderFeature, SphereFeature},
        primitive::{Cylinder, Sphere},
    };
    let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.6));
    let ball =
        SphereFeature::from_sphere(&cd_m_o, &Sphere::new(Point3::origin(), 0.05).expect("sphere")).expect("seen");
    let cyl = Cylinder::new(Point3::origin(), Vector3::y(), 0.05).expect("cylinder");
    let limbs = CylinderFeature::from_cylinder(&cd_m_o, &cyl).expect("seen");
    let sphere = text("sphere");
    let coarse_camera = "estimated_camera = { px = 880.0, py = 840.0, u0 = 330.0, v0 = 232.0 }";
    for (name, base, values) in [
        ("sphere", sphere.as_str(), vec![ball.xg, ball.yg, ball.a]),
        ("cylinder", CYLINDER, vec![limbs.limb1.rho, limbs.limb1.theta, limbs.limb2.rho, limbs.limb2.theta]),
    ] {
        let exact = run(&with_noise(base, "pixel_sigma = 0.0"));
        let noisy = run(&with_noise(base, "pixel_sigma = 1.0"));
        let coarse = run(&with_noise(base, coarse_camera));
        for r in [&exact, &noisy, &coarse] {
            assert_eq!(r.outcome, Outcome::Converged, "{name}: {}", r.message);
        }
        let plain = run(&base.replace("stop_error = 1e-6", "stop_error = 1e-3"));
        assert_eq!(norms(&exact), norms(&plain), "{name}: σ = 0 is the exact path");
        assert_ne!(norms(&noisy), norms(&exact), "{name}");
        assert_ne!(norms(&coarse), norms(&exact), "{name}");
        let d0 = (norms(&noisy)[0] - norms(&exact)[0]).abs();
        assert!(d0 > 1e-7 && d0 < 1e-2, "{name}: first ‖e‖ moved by {d0}");
        assert_ne!(noisy.final_error, exact.final_error, "{name}");
        // Desired features given as values (the true camera's, at the
        // desired pose): the exact run reaches that pose, a coarse
        // calibration converges elsewhere.
        let by_values = run(&with_noise(&with_values(base, &values), "pixel_sigma = 0.0"));
        let coarse_values = run(&with_noise(&with_values(base, &values), coarse_camera));
        assert_eq!(by_values.outcome, Outcome::Converged, "{name}: {}", by_values.message);
        assert_eq!(coarse_values.outcome, Outcome::Converged, "{name}: {}", coarse_values.message);
        // What the feature controls: the sphere centre in the camera frame;
        // the cylinder's axis point closest to the camera (motion along the
        // axis is free).
        let controlled = |p: &Pose| -> Vector3<f64> {
            let t = p.translation;
            if name == "sphere" {
                return t;
            }
            let u = p.rotation * Vector3::y();
            t - u * t.dot(&u)
        };
        let gap = |p: &Pose| (controlled(p) - controlled(&cd_m_o)).norm();
        let (dt_e, dt_c) = (gap(&by_values.final_c_m_o), gap(&coarse_values.final_c_m_o));
        let (dt_n, dr_n) = pose_gap(&noisy.final_c_m_o, &exact.final_c_m_o);
        println!(
            "{name}: final ‖e‖ exact {:.2e}, 1 px noise {:.2e}; noisy end {dt_n:.2e} m {dr_n:.2e}° from the exact one; \
             desired values: exact {dt_e:.2e} m from the goal, coarse intrinsics {dt_c:.2e} m",
            exact.final_error, noisy.final_error
        );
        assert!(dt_e < 2e-3, "{name}: {dt_e}");
        assert!(dt_c > 0.02, "{name}: coarse intrinsics moved the converged pose by {dt_c} m only");
    }
}

/// Issue 10: a gain with λ·dt ≥ 2 is warned about and the run ends in a
/// typed outcome, not a quiet iteration limit (the speed limits keep the
/// chattering camera bounded, so it does not diverge).
#[test]
fn a_discrete_time_unstable_gain_is_an_oscillation() {
    let base = text("ibvs-4-points");
    // dt = 0.04: λ = 49 → λ·dt = 1.96 < 2, λ = 51 → 2.04
    let stable = base.replace("gain = 0.5 ", "gain = 49.0 ");
    let unstable = base.replace("gain = 0.5 ", "gain = 51.0 ");
    let s = Scenario::from_toml(&unstable, "t").expect("valid");
    assert!(s.warnings().iter().any(|w| w.key == "control.gain" && w.message.contains("≥ 2")));
    assert_eq!(run(&stable).outcome, Outcome::Converged);
    let r = run(&unstable);
    assert_eq!(r.outcome, Outcome::Oscillation, "{}", r.message);
    assert!(r.message.contains("λ·dt = 2.040 ≥ 2"), "{}", r.message);
    assert!(r.iterations < 100, "stopped after {} iterations", r.iterations);
}

/// Issue 10: `run_through_local_minimum = true` keeps iterating where the
/// run would stop, and records where the local minimum was met.
#[test]
fn running_through_a_local_minimum_records_it() {
    let base = text("ibvs-local-minimum");
    let stopped = run(&base);
    assert_eq!(stopped.outcome, Outcome::LocalMinimum);
    assert_eq!((stopped.local_minimum_at, stopped.local_minimum_iterations), (None, 0));
    let through = run(&format!("run_through_local_minimum = true\n{base}"));
    println!(
        "stopped at {}, ran through to {} ({}), first local minimum at {:?}, {} iterations in one",
        stopped.iterations,
        through.iterations,
        through.outcome,
        through.local_minimum_at,
        through.local_minimum_iterations
    );
    assert_ne!(through.outcome, Outcome::LocalMinimum);
    assert!(through.iterations > stopped.iterations);
    assert_eq!(through.local_minimum_at, Some(stopped.iterations - 1));
    assert!(through.local_minimum_iterations >= 1);
}

/// Issue 10: a singular start (a UR5e at all-zero joints: the arm
/// stretched out, elbow singularity) is reported as such.
#[test]
fn a_singular_start_is_reported() {
    let base = text("arm-eye-in-hand");
    let regular = run(&base);
    assert!(regular.singular_start.is_none(), "{:?}", regular.singular_start);
    let zeros =
        base.replace("q0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]", "q0_deg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]");
    assert_ne!(zeros, base);
    let r = run(&zeros);
    let s = r.singular_start.expect("a singular start");
    println!("{}: {} (measure {:.2e}, threshold {:.2e})", r.outcome, r.message, s.measure, s.threshold);
    assert!(s.measure < s.threshold);
    assert!(r.message.contains("started at a singular configuration"), "{}", r.message);
}

/// Issue 10: poses given as roll–pitch–yaw, a quaternion or a 4x4 matrix
/// run the same scenario as the θu form (to round-off).
#[test]
fn the_pose_forms_run_the_same_scenario() {
    let base = text("ibvs-4-points");
    let initial = "t = [0.15, -0.1, 1.0]\ntu_deg = [10.0, -10.0, 50.0]";
    assert!(base.contains(initial));
    let p = vservo_core::Pose::from_translation_tu_deg([0.15, -0.1, 1.0], [10.0, -10.0, 50.0]);
    let (r, pi, y) = p.rpy();
    let deg = 180.0 / std::f64::consts::PI;
    let q = p.quaternion();
    let m = p.to_homogeneous();
    let rows: Vec<String> =
        (0..4).map(|i| format!("[{:?}, {:?}, {:?}, {:?}]", m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)])).collect();
    let forms = [
        format!("t = [0.15, -0.1, 1.0]\nrpy_deg = [{:?}, {:?}, {:?}]", r * deg, pi * deg, y * deg),
        format!("t = [0.15, -0.1, 1.0]\nquaternion = [{:?}, {:?}, {:?}, {:?}]", q.w, q.i, q.j, q.k),
        format!("matrix = [{}]", rows.join(", ")),
    ];
    let reference = run(&base);
    for f in &forms {
        let r = run(&base.replace(initial, f));
        assert_eq!(r.outcome, reference.outcome, "{f}");
        assert_eq!(r.iterations, reference.iterations, "{f}");
        let d = (r.final_c_m_o.to_homogeneous() - reference.final_c_m_o.to_homogeneous()).amax();
        assert!(d < 1e-9, "{f}: final poses differ by {d}");
    }
    // the desired pose too, and two rotations are refused at their key
    let desired = base.replace("tu_deg = [0.0, 0.0, 0.0]", "quaternion = [1.0, 0.0, 0.0, 0.0]");
    assert_ne!(desired, base);
    assert_eq!(run(&desired).iterations, reference.iterations);
    let two = base.replace(initial, &format!("{initial}\nrpy_deg = [0.0, 0.0, 0.0]"));
    let e = Scenario::from_toml(&two, "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("initial.tu_deg"), "{e}");
}

/// Issue 10, "Mobile robots as they are built": a 2-input unicycle without
/// a pan joint, its camera placed by `e_m_c`, integrated by Euler steps or
/// exactly.
#[test]
fn a_unicycle_without_pan_drives_to_the_point() {
    let base = text("mobile-robot-no-pan");
    let euler = run(&base);
    assert_eq!(euler.outcome, Outcome::Converged, "{}", euler.message);
    let rec = euler.recording.as_ref().expect("recorded");
    let first = rec.get(0).expect("a row");
    assert_eq!((first.q.len(), first.q_dot.len()), (3, 2), "[x, y, θ] and (v, ω)");
    // the point centred, 1 m ahead
    let p = euler.final_c_m_o.transform_point(&nalgebra::Point3::origin());
    assert!(p.x.abs() < 1e-5 && (p.z - 1.0).abs() < 1e-5, "{p:?}");
    // the exact arc gives another trajectory to the same goal
    let exact = run(&base.replace("integration = \"euler\"", "integration = \"exact\""));
    assert_eq!(exact.outcome, Outcome::Converged);
    assert_ne!(norms(&exact), norms(&euler));
    // e_m_c given as the default forward camera runs the pan robot unchanged
    let pan = text("mobile-robot");
    let explicit = pan
        .replace("pan0_deg = 0.0", "pan0_deg = 0.0\ne_m_c = { t = [0.05, 0.0, 0.0], rpy_deg = [-90.0, 0.0, -90.0] }");
    assert_ne!(explicit, pan);
    let (a, b) = (run(&pan), run(&explicit));
    assert_eq!(a.iterations, b.iterations);
    assert!((a.final_error - b.final_error).abs() < 1e-12);
    // settings the 2-input robot does not have are refused
    for (bad, key) in [
        (base.replace("pan = false", "pan = false\npan0_deg = 10.0"), "robot.pan0_deg"),
        (base.replace("max_speed = [0.5, 60.0]", "max_speed = [0.5, 60.0, 60.0]"), "robot.max_speed"),
    ] {
        let e = Scenario::from_toml(&bad, "t").expect_err("refused");
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
    }
}

/// Issue 10, catalogue 1: the vanishing point in scenario files, in its
/// three forms; the Cartesian built-in aligns the optical axis with the
/// corridor.
#[test]
fn the_vanishing_point_is_servoed_from_a_file() {
    let base = text("vanishing-point");
    let r = run(&base);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    // the corridor direction (target z) seen along the optical axis
    let axis = r.final_c_m_o.transform_vector(&nalgebra::Vector3::z());
    assert!(axis.x.abs() < 1e-5 && axis.y.abs() < 1e-5, "{axis:?}");
    // the polar forms, with a goal away from the principal point (where α
    // is undefined)
    let offset = base.replace(
        "[desired]                 # looking down the corridor: the vanishing point at the principal point\nt = [0.0, 0.0, 0.0]\ntu_deg = [0.0, 0.0, 0.0]",
        "[desired]\nt = [0.0, 0.0, 0.0]\ntu_deg = [3.0, 6.0, 0.0]",
    );
    assert_ne!(offset, base);
    for form in ["inverse-polar", "atan-polar"] {
        let r = run(&offset.replace("form = \"cartesian\"", &format!("form = \"{form}\"")));
        assert_eq!(r.outcome, Outcome::Converged, "{form}: {}", r.message);
    }
    // a wrong pair of lines is refused at its key
    let e = Scenario::from_toml(&base.replace("form = \"cartesian\"", "lines = [0, 0]"), "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("feature[0].lines"), "{e}");
}

/// Issue 10, "Any arm": an arm given by its DH table in the file; the
/// UR5e's own table runs the UR5e built-in to round-off.
#[test]
fn an_arm_from_a_dh_table_runs_like_the_built_in_model() {
    use vservo_sim::robot::SerialArm;
    let base = text("arm-eye-in-hand");
    let rows: Vec<String> = SerialArm::ur5e_table()
        .iter()
        .map(|j| {
            format!(
                "{{ a = {:?}, alpha_deg = {:?}, d = {:?}, theta_deg = {:?}, limits = [{:?}, {:?}] }}",
                j.a,
                j.alpha.to_degrees(),
                j.d,
                j.theta.to_degrees(),
                j.limit.min.to_degrees(),
                j.limit.max.to_degrees()
            )
        })
        .collect();
    let table = base.replace("model = \"ur5e\"", &format!("model = {{ dh = [{}] }}", rows.join(", ")));
    assert_ne!(table, base);
    let (a, b) = (run(&base), run(&table));
    assert_eq!(a.outcome, Outcome::Converged);
    assert_eq!((a.outcome, a.iterations), (b.outcome, b.iterations));
    let d = (a.final_c_m_o.to_homogeneous() - b.final_c_m_o.to_homogeneous()).amax();
    assert!(d < 1e-9, "final poses differ by {d}");
    // a table of another length needs as many joint values
    let short = table.replace("q0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]", "q0_deg = [0.0, -100.0, 100.0]");
    let e = Scenario::from_toml(&short, "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("robot.q0_deg"), "{e}");
    assert!(e.message.contains("needs 6 joint values"), "{e}");
}

/// Issue 10, "Any arm": the hand-eye transform the controller believes can
/// differ from the true one (a calibration error): the law uses the
/// estimated `c_J`.
#[test]
fn a_hand_eye_error_changes_the_law_not_the_camera() {
    let base = text("arm-eye-in-hand");
    let exact = run(&base);
    let same = run(&base.replace("kind = \"arm\"\n", "kind = \"arm\"\nestimated_e_m_c = { t = [0.0, 0.0, 0.0] }\n"));
    assert_eq!(norms(&same), norms(&exact), "the true transform changes nothing");
    let wrong = base.replace(
        "kind = \"arm\"\n",
        "kind = \"arm\"\nestimated_e_m_c = { t = [0.01, 0.0, 0.02], tu_deg = [0.0, 5.0, 0.0] }\n",
    );
    let r = run(&wrong);
    assert_eq!(r.outcome, Outcome::Converged, "IBVS is robust to a 5° hand-eye error: {}", r.message);
    assert_ne!(norms(&r), norms(&exact));
    // the camera reaches the same image goal, hence the same pose
    let d = (r.final_c_m_o.to_homogeneous() - exact.final_c_m_o.to_homogeneous()).amax();
    assert!(d < 1e-5, "{d}");
}
