//! Building a [`Simulation`]: from a scenario, optionally with another
//! initial pose, the user's own robot (any [`Robot`]) and the user's own
//! features ([`FeatureSource`]), so that a robot or a feature the schema
//! does not describe can be simulated without forking the crate.

use super::Simulation;
use super::measure::CompiledFeature;
use super::secondary::Secondaries;
use super::world::{self, Cameras};
use crate::scenario::{ControlSpec, FeedForwardSpec, GainSpec, InverseSpec, Scenario};
use crate::{Robot, SimError};
use nalgebra::DMatrix;
use vservo_core::{
    Pose,
    control::{Gain, InverseMethod, KalmanConfig, Mounting, Servo, ServoConfig, TargetMotion, Task},
    testing::Lcg,
};

/// A visual feature measured by the user's code at every iteration, for
/// what the scenario schema cannot express.
///
/// It sees the true poses of the targets (no pixel noise, no calibration
/// error: the user's code decides what it measures) and pushes its rows
/// after the scenario's own features.
pub trait FeatureSource: Send {
    /// Pushes this iteration's features and their desired values into
    /// `task`: `current[i]` is `c_m_oi` of target `i` now, `desired[i]` at
    /// the goal (both object-to-camera transforms, metres). An error
    /// (degenerate geometry, a point behind the camera) ends the run with
    /// the `feature-left-image` outcome.
    fn push(&mut self, task: &mut Task, current: &[Pose], desired: &[Pose]) -> vservo_core::Result<()>;
}

/// Builds a [`Simulation`] (see [`Simulation::builder`]).
pub struct SimulationBuilder<'a> {
    scenario: &'a Scenario,
    initial: Option<Pose>,
    robot: Option<Box<dyn Robot + Send>>,
    features: Vec<Box<dyn FeatureSource>>,
    noise_seed: Option<u64>,
}

impl<'a> SimulationBuilder<'a> {
    pub(super) fn new(scenario: &'a Scenario) -> Self {
        Self { scenario, initial: None, robot: None, features: Vec::new(), noise_seed: None }
    }

    /// Seeds the pixel noise and the rendered frames' noise with `seed`
    /// instead of `[noise] seed`.
    pub fn noise_seed(mut self, seed: u64) -> Self {
        self.noise_seed = Some(seed);
        self
    }

    /// The noise of sample `i` of a study of this scenario (a sweep, a
    /// list of starts): seeded by `derive_seed([noise] seed, !i)`
    /// (`vservo_core::random::derive_seed`), so every sample has its own
    /// noise and sample `i` the same in every scheme of a comparison
    /// (common random numbers).
    pub fn noise_of_sample(self, i: usize) -> Self {
        let seed = vservo_core::random::derive_seed(self.scenario.noise.seed, !(i as u64));
        self.noise_seed(seed)
    }

    /// Starts from `c_m_o` (target 0 in the camera frame) instead of the
    /// scenario's `[initial]`. An eye-to-hand arm whose camera is fixed by
    /// `[robot] f_m_c` then starts at the joint configuration that holds
    /// the object there ([`Scenario::reaching`]); [`SimError::Unreachable`]
    /// when there is none within its limits.
    pub fn initial_pose(mut self, c_m_o: Pose) -> Self {
        self.initial = Some(c_m_o);
        self
    }

    /// Simulates `robot` instead of the scenario's `[robot]` (which is then
    /// not used). The targets are placed so that the camera sees target 0
    /// at the initial pose from the robot's current configuration; for an
    /// eye-to-hand robot ([`Robot::carried_object`]) target 0 is the
    /// carried object.
    pub fn robot(mut self, robot: impl Robot + Send + 'static) -> Self {
        self.robot = Some(Box::new(robot));
        self
    }

    /// Adds a feature of the user's, measured after the scenario's own
    /// features. With at least one, the scenario may have no `[[feature]]`.
    pub fn feature(mut self, feature: impl FeatureSource + 'static) -> Self {
        self.features.push(Box::new(feature));
        self
    }

    /// Validates the scenario and builds the simulation.
    ///
    /// Errors: [`SimError::Scenario`] for a scenario that breaks a rule of
    /// the schema, [`SimError::NonFinite`] for a non-finite initial pose,
    /// and the errors of the robot, the targets and the control law.
    pub fn build(self) -> Result<Simulation, SimError> {
        let needs_features = self.features.is_empty();
        crate::scenario::validate_for_simulation(self.scenario, needs_features).map_err(Box::new)?;
        let c_m_o = &self.initial.unwrap_or_else(|| self.scenario.initial_pose());
        if !c_m_o.is_finite() {
            return Err(SimError::NonFinite { what: "initial pose c_m_o" });
        }
        // A camera fixed by `f_m_c` sees the object where the arm holds it:
        // another start is another arm configuration.
        let mut owned = match self.initial {
            Some(c_m_o) if self.robot.is_none() => self.scenario.reaching(&c_m_o)?,
            _ => None,
        };
        if let Some(seed) = self.noise_seed {
            owned.get_or_insert_with(|| self.scenario.clone()).noise.seed = seed;
        }
        let scenario = owned.as_ref().unwrap_or(self.scenario);
        let cams = Cameras::new(scenario)?;
        let geometry = scenario.targets.iter().map(world::geometry).collect::<Result<Vec<_>, _>>()?;
        let o0_m_oi: Vec<Pose> =
            scenario.targets.iter().map(|t| t.pose.as_ref().map(world::scenario_pose).unwrap_or_default()).collect();
        let self_robot_given = self.robot.is_some();
        let (robot, f_m_o0) = match self.robot {
            Some(robot) => {
                // The target is carried (eye-to-hand) or placed where the
                // camera sees it at the initial pose.
                let f_m_o0 = match robot.carried_object() {
                    Some(f_m_o) if robot.mounting() == Mounting::EyeToHand => f_m_o,
                    _ => robot.f_m_c() * *c_m_o,
                };
                (robot, f_m_o0)
            }
            None => world::robot(scenario, c_m_o)?,
        };
        let eye_to_hand = robot.mounting() == Mounting::EyeToHand;
        let targets = scenario
            .targets
            .iter()
            .zip(&o0_m_oi)
            .map(|(t, o0_m_oi)| world::target(t, f_m_o0 * *o0_m_oi))
            .collect::<Result<Vec<_>, _>>()?;
        let cd_m_o = scenario.desired_pose().unwrap_or(*c_m_o);
        let desired_c_m_o: Vec<Pose> = o0_m_oi.iter().map(|p| cd_m_o * *p).collect();
        let features = scenario
            .features
            .iter()
            .map(|f| CompiledFeature::new(f, &geometry, &cams, &desired_c_m_o))
            .collect::<Result<Vec<_>, _>>()?;
        let tracked =
            geometry.iter().enumerate().flat_map(|(i, g)| g.image_points().into_iter().map(move |p| (i, p))).collect();
        let mounting = match robot.mounting() {
            Mounting::FreeCamera => Mounting::FreeCamera,
            // The robots give c_J with the eye-to-hand sign already in it.
            Mounting::EyeInHand | Mounting::EyeToHand => Mounting::EyeInHand,
        };
        let servo = Servo::new(servo_config(&scenario.control, scenario.dt, mounting)?)?;
        let stack = super::stack::StackLaw::new(servo.config(), scenario, self.features.len())?;
        let n = robot.dof();
        let n_control = if mounting == Mounting::FreeCamera { 6 } else { n };
        let secondary = Secondaries::new(&scenario.secondary, &scenario.robot, robot.as_ref(), n_control)?;
        let n_targets = targets.len();
        let pose_source = super::pose_source::PoseSource::new(scenario, &geometry, &cams, &desired_c_m_o)?;
        let camera = super::camera_loop::CameraLoop::new(scenario, &geometry, &cams, &desired_c_m_o)?;
        // Room for the scenario's rows and a generous share for the user's
        // features (a task grows when it must).
        let rows = 32 + 32 * self.features.len();
        let large = super::law::LargeProjection::new(scenario, n_control)?;

        let zoom = super::zoom::Zoom::new(&scenario.robot, &cams);
        if zoom.is_some() && (mounting != Mounting::FreeCamera || !self.features.is_empty()) {
            return Err(SimError::InvalidParameter {
                what: "robot.zoom",
                reason: "the zoom needs the scenario's free camera and its pixel-point features only",
            });
        }
        let mut sim = Simulation {
            scenario: scenario.clone(),
            cams,
            geometry,
            targets,
            o0_m_oi,
            eye_to_hand,
            robot,
            features,
            custom: self.features,
            desired_c_m_o,
            tracked,
            task: Task::with_capacity(rows),
            task_ff: Task::with_capacity(rows),
            servo,
            stack,
            secondary,
            jacobian: DMatrix::zeros(6, n),
            rng: Lcg::new(scenario.noise.seed),
            c_m_o: vec![Pose::identity(); n_targets],
            scratch_c_m_o: vec![Pose::identity(); n_targets],
            de_dt: Vec::with_capacity(32),
            pose_source,
            estimated_c_m_o: vec![Pose::identity(); n_targets],
            camera,
            controller_arm: if self_robot_given { None } else { world::controller_arm(scenario)? },
            estimation: super::estimation::Estimation::new(scenario),
            large,
            zoom,
        };
        sim.learn_interaction()?;
        Ok(sim)
    }
}

/// Core's gain for a file's gain.
pub(super) fn gain(g: GainSpec) -> Result<Gain, SimError> {
    Ok(match g {
        GainSpec::Constant(l) => Gain::Constant(l),
        GainSpec::Adaptive([l0, linf, lp0]) => Gain::adaptive(l0, linf, lp0)?,
    })
}

fn servo_config(c: &ControlSpec, dt: f64, mounting: Mounting) -> Result<ServoConfig, SimError> {
    let interaction = c.interaction.choice();
    let gain = gain(c.gain)?;
    let inverse = match c.inverse {
        InverseSpec::PseudoInverse => match c.rank_threshold {
            Some(t) => InverseMethod::PseudoInverse { threshold: t },
            None => InverseMethod::pseudo_inverse(),
        },
        InverseSpec::DampedLeastSquares => InverseMethod::DampedLeastSquares { mu: c.damping.unwrap_or(0.01) },
        InverseSpec::Transpose => InverseMethod::Transpose,
    };
    let target_motion = match c.feed_forward {
        FeedForwardSpec::None => TargetMotion::Static,
        FeedForwardSpec::Known => TargetMotion::Known,
        FeedForwardSpec::Kalman => TargetMotion::Estimated(match &c.kalman {
            Some(k) => KalmanConfig { process_variance: k.process_noise, measurement_variance: k.measurement_noise },
            None => KalmanConfig::default(),
        }),
    };
    let config = ServoConfig {
        interaction,
        inverse,
        gain,
        saturation: None,
        mounting,
        integral: c.integral,
        anti_windup: c.anti_windup && c.integral.is_some(),
        target_motion,
        period: Some(dt),
        continuity: c.continuity,
        ..ServoConfig::default()
    };
    config.validate()?;
    Ok(config)
}
