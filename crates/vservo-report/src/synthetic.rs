//! Synthetic runs (made-up data with known shapes) for the report's tests
//! and for trying the plots without a simulation.

use crate::model::{IterationRecord, PoseRecord, RunData};
use vservo_sim::runner::Outcome;

/// Desired image points (pixels): a square centred in a 640x480 image.
pub const DESIRED: [[f64; 2]; 4] = [[240.0, 160.0], [400.0, 160.0], [400.0, 320.0], [240.0, 320.0]];

/// An exponentially decaying run of `n` iterations with gain `lambda`
/// (1/s), `dt = 0.05 s`: four image points move on straight lines from a
/// rotated, shrunk and shifted square to the centred 160 px square (240..400 x 160..320 px); the camera pose decays
/// exponentially to `c*_m_o = (0, 0, 0.8 m)`.
pub fn exponential_run(name: &str, n: usize, lambda: f64) -> RunData {
    let dt = 0.05;
    let (px, u0, v0) = (800.0, 320.0, 240.0);
    let start: Vec<[f64; 2]> = DESIRED
        .iter()
        .map(|p| {
            let (x, y) = (p[0] - u0, p[1] - v0);
            let (s, c) = 0.5f64.sin_cos();
            [u0 + 60.0 + 0.7 * (c * x - s * y), v0 + 40.0 + 0.7 * (s * x + c * y)]
        })
        .collect();
    let t_goal = [0.0, 0.0, 0.8];
    let t0 = [0.15, -0.1, 1.3];
    let tu0 = [0.2, -0.15, 0.5];
    let mut iterations = Vec::with_capacity(n);
    for k in 0..n {
        let f = (-lambda * dt * k as f64).exp();
        let pts: Vec<[f64; 2]> =
            start.iter().zip(&DESIRED).map(|(a, d)| [d[0] + (a[0] - d[0]) * f, d[1] + (a[1] - d[1]) * f]).collect();
        let s: Vec<f64> = pts.iter().flat_map(|p| [(p[0] - u0) / px, (p[1] - v0) / px]).collect();
        let s_star: Vec<f64> = DESIRED.iter().flat_map(|p| [(p[0] - u0) / px, (p[1] - v0) / px]).collect();
        let e: Vec<f64> = s.iter().zip(&s_star).map(|(a, b)| a - b).collect();
        let e_norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        let t: [f64; 3] = std::array::from_fn(|i| t_goal[i] + (t0[i] - t_goal[i]) * f);
        let tu: [f64; 3] = std::array::from_fn(|i| tu0[i] * f);
        let v: [f64; 6] =
            std::array::from_fn(|i| if i < 3 { -lambda * (t[i] - t_goal[i]) } else { -lambda * tu[i - 3] });
        iterations.push(IterationRecord {
            iter: k,
            time: k as f64 * dt,
            e_norm,
            e,
            s,
            v,
            a: v,
            c_m_o: PoseRecord::new(t, tu),
            cond_l_hat: Some(5.0 + 20.0 * f),
            min_eig_l_hat_pinv_l: Some(1.0 - 0.3 * f + 0.02 * (k as f64 * 0.2).sin()),
            image_points: pts.into_iter().map(Some).collect(),
        });
    }
    RunData {
        name: name.to_string(),
        scenario_toml: format!(
            "# synthetic run\nname = \"{name}\"\n[control]\nlaw = \"ibvs\"\nlambda = {lambda}\ndt = {dt}\n[[target.points]]\nxyz = [-0.1, -0.1, 0.0]\n"
        ),
        dt,
        outcome: Some(Outcome::Converged),
        summary: vec![
            ("control law".into(), "v = −λ L̂⁺ e".into()),
            ("gain λ".into(), format!("{lambda}")),
            ("features".into(), "4 image points".into()),
        ],
        error_names: (1..=4).flat_map(|i| [format!("x{i}"), format!("y{i}")]).collect(),
        iterations,
        desired_image_points: DESIRED.iter().copied().map(Some).collect(),
        image_size: (640, 480),
        desired_pose: Some(PoseRecord::new(t_goal, [0.0; 3])),
        camera: None,
        joints: None,
        fixed_camera: false,
        error_levels: Vec::new(),
    }
}

/// `run` with its applied screw clamped to ±0.03 (a saturating robot).
pub fn saturated(mut run: RunData) -> RunData {
    for it in &mut run.iterations {
        it.a = it.v.map(|x| x.clamp(-0.03, 0.03));
    }
    run
}

fn filled(n: usize, value: f64, points: Option<[f64; 2]>) -> RunData {
    RunData {
        name: "filled".into(),
        dt: value,
        iterations: (0..n)
            .map(|k| IterationRecord {
                iter: k,
                time: value,
                e_norm: value,
                e: vec![value; 3],
                s: vec![value; 3],
                v: [value; 6],
                a: [value; 6],
                c_m_o: PoseRecord::new([value; 3], [value; 3]),
                cond_l_hat: Some(value),
                min_eig_l_hat_pinv_l: Some(value),
                image_points: vec![points; 2],
            })
            .collect(),
        desired_image_points: vec![points],
        image_size: (0, 0),
        desired_pose: Some(PoseRecord::new([value; 3], [value; 3])),
        camera: None,
        joints: None,
        fixed_camera: false,
        error_levels: Vec::new(),
        ..Default::default()
    }
}

/// Runs that must not break the report, with a description.
pub fn degenerate_runs() -> Vec<(&'static str, RunData)> {
    let mut out = vec![
        ("empty run", RunData::default()),
        ("single iteration", exponential_run("one", 1, 0.5)),
        ("two iterations", exponential_run("two", 2, 0.5)),
        ("constant values", filled(50, 0.3, Some([10.0, 10.0]))),
        ("all zero (log of zero)", filled(20, 0.0, Some([0.0, 0.0]))),
        ("all NaN", filled(20, f64::NAN, Some([f64::NAN, f64::NAN]))),
        ("all +inf", filled(20, f64::INFINITY, Some([f64::INFINITY, 1.0]))),
        ("all -inf", filled(20, f64::NEG_INFINITY, None)),
        ("huge values", filled(20, 1e300, Some([1e300, -1e300]))),
        ("subnormal values", filled(20, 1e-320, Some([1e-320, 1e-320]))),
        ("one iteration, constant", filled(1, 2.0, Some([3.0, 4.0]))),
    ];
    // An ordinary run with holes: NaN here and there, lost points, a
    // changing error length, a huge spike, no conditioning data, points far
    // outside the image.
    let mut holes = exponential_run("holes", 120, 0.5);
    for (k, it) in holes.iterations.iter_mut().enumerate() {
        if k % 17 == 3 {
            it.e_norm = f64::NAN;
            it.e[1] = f64::INFINITY;
            it.v[2] = f64::NAN;
            it.c_m_o.translation[0] = f64::NAN;
        }
        if (40..60).contains(&k) {
            it.image_points[2] = None;
            it.e.truncate(6);
        }
        if k == 70 {
            it.v[0] = 1e300;
            it.image_points[0] = Some([1e6, -1e6]);
        }
        it.cond_l_hat = None;
        it.min_eig_l_hat_pinv_l = if k % 2 == 0 { None } else { Some(-0.5) };
    }
    holes.desired_image_points.push(None);
    holes.image_size = (0, 480);
    out.push(("run with holes", holes));
    let mut no_points = exponential_run("no points", 30, 0.5);
    for it in &mut no_points.iterations {
        it.image_points.clear();
    }
    no_points.desired_image_points.clear();
    no_points.desired_pose = None;
    out.push(("no image points, no desired pose", no_points));
    out
}

/// A run of `n` iterations whose every number is drawn from a mix of
/// ordinary values, zeros, extremes, subnormals, NaN and infinities.
pub fn garbage_run(state: &mut u64, n: usize) -> RunData {
    let mut next = || {
        *state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        let r = (*state >> 33) as f64 / (1u64 << 31) as f64;
        match (*state >> 20) % 12 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => 1e300,
            5 => -1e149,
            6 => 1e-310,
            _ => 2.0 * r - 1.0,
        }
    };
    let mut run = RunData { name: "garbage".into(), dt: next(), image_size: (7, 0), ..Default::default() };
    for k in 0..n {
        let mut arr6 = || std::array::from_fn::<f64, 6, _>(|_| next());
        let (v, a) = (arr6(), arr6());
        let c_m_o = PoseRecord::new([next(), next(), next()], [next(), next(), next()]);
        let e: Vec<f64> = (0..(k % 5)).map(|_| next()).collect();
        let image_points = (0..3).map(|j| if j == 1 { None } else { Some([next() * 500.0, next() * 500.0]) }).collect();
        run.iterations.push(IterationRecord {
            iter: k,
            time: next(),
            e_norm: next(),
            s: e.clone(),
            e,
            v,
            a,
            c_m_o,
            cond_l_hat: Some(next()),
            min_eig_l_hat_pinv_l: Some(next()),
            image_points,
        });
    }
    run.desired_image_points = vec![Some([next(), next()]), None];
    run.desired_pose = Some(PoseRecord::new([next(), next(), next()], [next(), next(), next()]));
    run
}
