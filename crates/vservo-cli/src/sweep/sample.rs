//! The samples of a sweep: the initial pose of sample `i`, drawn in the
//! robot's own degrees of freedom, and one sample run (an invalid start
//! when a tracked point is outside the image or behind the camera there).
//!
//! Every sample has its own generator, seeded from the sweep seed and `i`,
//! so the samples are the same whatever the thread scheduling and, with
//! `--compare`, the same draw is applied to every scheme's own centre.
//!
//! * free camera, arm, eye-to-hand ([`Motion::SixDof`]): `c_m_o = cd_m_o ·
//!   D`, the object frame moved by a translation uniform in `±translation`
//!   per axis (object axes) and rotated about its origin by an angle
//!   uniform in `[0, rotation_deg]` about a uniformly random axis: the
//!   camera is displaced *around the target* (an eye-to-hand arm whose
//!   camera is fixed by `f_m_c` moves the object instead: its joints are
//!   solved by inverse kinematics from `q0_deg`, and a pose it cannot reach
//!   is an invalid start);
//! * pan-tilt ([`Motion::PanTilt`]): the head cannot translate; the desired
//!   configuration is `q0 + δq`, `δq = a (cos φ, sin φ)` with `a` uniform in
//!   `[0, rotation_deg]` and `φ` uniform, and `c_m_o = c(q0)_m_c(q0 + δq) ·
//!   cd_m_o` through the head's own kinematics, so the desired view is
//!   exactly reachable;
//! * unicycle ([`Motion::Planar`]): the base moves on the ground, so the
//!   camera (level, `y` axis vertical) moves in its `x`–`z` plane and turns
//!   about its `y` axis: `c_m_o = P · cd_m_o`, `P` a translation `(tx, 0,
//!   tz)` uniform in `±translation` per axis and a rotation about `y`
//!   uniform in `±rotation_deg`.

use vservo::core::random::derive_seed;
use vservo::core::testing::Lcg;
use vservo::sim::Robot as _;
use vservo::sim::SimError;
use vservo::sim::robot::PanTilt;
use vservo::sim::runner::{Outcome, RunOptions, Simulation};
use vservo::sim::scenario::{RobotSpec, Scenario};
use vservo::{Pose, ThetaU};

use super::Ranges;
use vservo::report::model::SampleOutcome;

/// The degrees of freedom a sweep displaces the camera in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Translation and rotation (free camera, arms, eye-to-hand).
    SixDof,
    /// Pan and tilt about the head's axes from the initial joints (rad).
    PanTilt {
        /// Initial `[pan, tilt]` (rad).
        q0: [f64; 2],
    },
    /// Ground-plane motion of a mobile base: camera `x`–`z` translation and
    /// rotation about the camera `y` axis.
    Planar,
}

impl Motion {
    /// The motion of `s`'s robot.
    pub fn of(s: &Scenario) -> Self {
        match &s.robot {
            RobotSpec::PanTilt { q0_deg, .. } => Motion::PanTilt { q0: q0_deg.map(f64::to_radians) },
            RobotSpec::Unicycle { .. } => Motion::Planar,
            _ => Motion::SixDof,
        }
    }

    /// How the samples are drawn, for the report's settings (name, value).
    pub fn describe(&self, r: &Ranges) -> [(String, String); 2] {
        match self {
            Motion::SixDof => [
                ("translation".into(), format!("uniform in ±{} m per axis (object frame)", r.translation)),
                ("rotation".into(), format!("uniform in [0, {}]° about a uniform random axis", r.rotation_deg)),
            ],
            Motion::PanTilt { .. } => [
                ("translation".into(), "none (a pan-tilt head cannot translate)".into()),
                (
                    "rotation".into(),
                    format!("pan and tilt offsets a·(cos φ, sin φ), a uniform in [0, {}]°, φ uniform", r.rotation_deg),
                ),
            ],
            Motion::Planar => [
                (
                    "translation".into(),
                    format!("uniform in ±{} m along the camera x and z (ground plane)", r.translation),
                ),
                ("rotation".into(), format!("about the camera y axis (vertical), uniform in ±{}°", r.rotation_deg)),
            ],
        }
    }

    /// The initial pose of sample `i` around the centre `cd_m_o`; an error
    /// message when the drawn configuration is beyond the robot's limits.
    pub fn initial_pose(&self, r: &Ranges, i: usize, cd_m_o: &Pose) -> Result<Pose, String> {
        let mut rng = Lcg::new(derive_seed(r.seed, i as u64));
        match self {
            Motion::SixDof => Ok(*cd_m_o * displacement_with(&mut rng, r)),
            Motion::PanTilt { q0 } => {
                let a = rng.range(0.0, r.rotation_deg.to_radians());
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let q = [q0[0] + a * phi.cos(), q0[1] + a * phi.sin()];
                let mut head = PanTilt::new();
                head.set_joint_positions(q0).map_err(|e| format!("initial pan-tilt joints: {e}"))?;
                let f_m_c0 = head.f_m_c();
                head.set_joint_positions(&q).map_err(|e| {
                    format!("desired pan-tilt joints ({:.1}°, {:.1}°): {e}", q[0].to_degrees(), q[1].to_degrees())
                })?;
                Ok(f_m_c0.inverse() * head.f_m_c() * *cd_m_o)
            }
            Motion::Planar => {
                let tx = rng.range(-r.translation, r.translation);
                let tz = rng.range(-r.translation, r.translation);
                let yaw = rng.range(-r.rotation_deg, r.rotation_deg).to_radians();
                let c_m_cd = Pose::new(vservo::nalgebra::Vector3::new(tx, 0.0, tz), ThetaU::new(0.0, yaw, 0.0));
                Ok(c_m_cd * *cd_m_o)
            }
        }
    }
}

fn displacement_with(rng: &mut Lcg, r: &Ranges) -> Pose {
    let t = rng.vector3(r.translation);
    let [x, y, z] = loop {
        let a = [rng.normal(), rng.normal(), rng.normal()];
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if n > 1e-6 {
            break a.map(|c| c / n);
        }
    };
    let angle = rng.range(0.0, r.rotation_deg.to_radians());
    Pose::new(t, ThetaU::new(x * angle, y * angle, z * angle))
}

/// The six-dof displacement `D_i` of sample `i` (object frame):
/// translation uniform in `±translation` per axis, rotation by an angle
/// uniform in `[0, rotation_deg]` about a uniform random axis.
pub fn displacement(r: &Ranges, i: usize) -> Pose {
    let mut rng = Lcg::new(derive_seed(r.seed, i as u64));
    displacement_with(&mut rng, r)
}

/// Angle (°) between the initial and desired camera orientations, and
/// distance (m) between their centres.
pub fn offset(c_m_o: &Pose, cd_m_o: &Pose) -> (f64, f64) {
    let cd_m_c = *cd_m_o * c_m_o.inverse();
    (cd_m_c.theta_u().angle().to_degrees(), cd_m_c.translation.norm())
}

/// How one sample ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRun {
    /// The outcome.
    pub outcome: SampleOutcome,
    /// Iterations run (0 for an invalid start or an error).
    pub iterations: usize,
    /// `‖e‖` at the last iteration (`NaN` without any).
    pub final_error: f64,
    /// Why the sample is an error or an invalid start.
    pub message: Option<String>,
}

impl SampleRun {
    fn not_run(outcome: SampleOutcome, message: String) -> Self {
        Self { outcome, iterations: 0, final_error: f64::NAN, message: Some(message) }
    }
}

/// Runs `s` from `c_m_o`. A start with a tracked point outside the image
/// or behind the camera, a run stopped at iteration 0 by
/// `feature-left-image`, or a start an eye-to-hand arm with a fixed camera
/// (`[robot] f_m_c`) cannot reach within its joint limits, is
/// [`SampleOutcome::InvalidStart`].
///
/// The pixel and image noise is that of sample `sample`
/// (`SimulationBuilder::noise_of_sample`): every sample has its own.
pub fn run_sample(s: &Scenario, c_m_o: &Pose, sample: usize) -> SampleRun {
    let mut sim = match Simulation::builder(s).initial_pose(*c_m_o).noise_of_sample(sample).build() {
        Ok(sim) => sim,
        // An arm holding the object for a fixed camera cannot get there.
        Err(e @ SimError::Unreachable { .. }) => {
            return SampleRun::not_run(
                SampleOutcome::InvalidStart,
                format!("the arm cannot hold the object there: {e}"),
            );
        }
        Err(e) => return SampleRun::not_run(SampleOutcome::Error, e.to_string()),
    };
    match sim.initial_view_problem() {
        Ok(None) => {}
        Ok(Some(why)) => return SampleRun::not_run(SampleOutcome::InvalidStart, why),
        Err(e) => return SampleRun::not_run(SampleOutcome::Error, e.to_string()),
    }
    match sim.run(RunOptions { record: false, analysis: false, frames_every: 0 }) {
        Ok(r) if r.outcome == Outcome::FeatureLeftImage && r.iterations == 0 => {
            SampleRun::not_run(SampleOutcome::InvalidStart, r.message)
        }
        Ok(r) => SampleRun {
            outcome: SampleOutcome::Run(r.outcome),
            iterations: r.iterations,
            final_error: r.final_error,
            message: None,
        },
        Err(e) => SampleRun::not_run(SampleOutcome::Error, e.to_string()),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn displacements_are_reproducible_and_in_range() {
        let r = Ranges { translation: 0.2, rotation_deg: 60.0, seed: 7 };
        let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.75], [0.0, 0.0, 0.0]);
        let mut max_angle: f64 = 0.0;
        for i in 0..500 {
            let d = displacement(&r, i);
            assert_eq!(d, displacement(&r, i));
            assert_eq!(Motion::SixDof.initial_pose(&r, i, &cd_m_o).unwrap(), cd_m_o * d);
            assert!(d.translation.iter().all(|x| x.abs() <= 0.2));
            let angle = d.theta_u().angle().to_degrees();
            assert!(angle <= 60.0 + 1e-9);
            max_angle = max_angle.max(angle);
            let c_m_o = cd_m_o * d;
            let (rot, dist) = offset(&c_m_o, &cd_m_o);
            assert!((rot - angle).abs() < 1e-6, "{rot} vs {angle}");
            assert!(dist.is_finite());
        }
        assert!(max_angle > 50.0);
        let other = Ranges { seed: 8, ..r };
        assert_ne!(displacement(&r, 0), displacement(&other, 0));
        assert_ne!(displacement(&r, 0), displacement(&r, 1));
    }

    #[test]
    fn pan_tilt_samples_only_rotate_the_camera() {
        let r = Ranges { translation: 0.2, rotation_deg: 30.0, seed: 3 };
        let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]);
        let m = Motion::PanTilt { q0: [0.1, -0.2] };
        let mut max_angle: f64 = 0.0;
        for i in 0..200 {
            let c_m_o = m.initial_pose(&r, i, &cd_m_o).unwrap();
            let c_m_cd = c_m_o * cd_m_o.inverse();
            // The camera centre does not move, whatever --translation.
            assert!(c_m_cd.translation.norm() < 1e-12, "{:?}", c_m_cd.translation);
            let (rot, _) = offset(&c_m_o, &cd_m_o);
            assert!(rot <= 30.0 * 1.001, "{rot}");
            max_angle = max_angle.max(rot);
        }
        assert!(max_angle > 25.0);
    }

    #[test]
    fn planar_samples_stay_in_the_ground_plane() {
        let r = Ranges { translation: 0.2, rotation_deg: 30.0, seed: 3 };
        let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]);
        for i in 0..200 {
            let c_m_o = Motion::Planar.initial_pose(&r, i, &cd_m_o).unwrap();
            let c_m_cd = c_m_o * cd_m_o.inverse();
            let t = c_m_cd.translation;
            assert!(t.y.abs() < 1e-12 && t.x.abs() <= 0.2 && t.z.abs() <= 0.2, "{t:?}");
            let tu = c_m_cd.theta_u().0;
            assert!(tu.x.abs() < 1e-12 && tu.z.abs() < 1e-12 && tu.y.abs() <= 30f64.to_radians() + 1e-12);
        }
    }

    /// The unicycle drawn in six dof (the sweep before issue #10) never
    /// converges: the desired view is out of its reach. Drawn on the
    /// ground plane, the valid starts converge.
    #[test]
    fn a_unicycle_converges_only_from_ground_plane_samples() {
        let s = crate::source::load("mobile-robot").unwrap().scenario;
        assert_eq!(Motion::of(&s), Motion::Planar);
        let r = Ranges { translation: 0.1, rotation_deg: 15.0, seed: 0 };
        let cd_m_o = s.desired_pose().unwrap();
        let tally = |m: Motion| {
            let runs: Vec<SampleRun> =
                (0..12).map(|i| run_sample(&s, &m.initial_pose(&r, i, &cd_m_o).unwrap(), i)).collect();
            let n = |o: SampleOutcome| runs.iter().filter(|x| x.outcome == o).count();
            (n(SampleOutcome::Run(Outcome::Converged)), n(SampleOutcome::InvalidStart))
        };
        let (six_ok, six_invalid) = tally(Motion::SixDof);
        let (planar_ok, planar_invalid) = tally(Motion::Planar);
        assert_eq!(six_ok, 0, "six-dof samples: {six_invalid} invalid");
        assert!(planar_ok > 0 && planar_ok == 12 - planar_invalid, "{planar_ok} converged, {planar_invalid} invalid");
    }

    /// Each sample has its own noise: the same start as two samples ends
    /// differently, as the same sample identically; without noise the
    /// sample index changes nothing.
    #[test]
    fn every_sample_has_its_own_noise() {
        let mut s = crate::source::load("ibvs-4-points").unwrap().scenario;
        let start = s.initial_pose();
        let exact: Vec<f64> = (0..2).map(|i| run_sample(&s, &start, i).final_error).collect();
        assert_eq!(exact[0], exact[1]);
        s.noise.pixel_sigma = 0.5;
        let noisy: Vec<f64> = (0..2).map(|i| run_sample(&s, &start, i).final_error).collect();
        assert_ne!(noisy[0], noisy[1]);
        // Sample 1 again: the same noise.
        assert_eq!(run_sample(&s, &start, 1).final_error, noisy[1]);
    }
}
