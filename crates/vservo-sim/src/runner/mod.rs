//! The closed loop of a scenario: measure the features, compute the
//! control law, move the robot, record everything, and stop on a distinct
//! outcome.
//!
//! One iteration `k` (time `t = k·dt`):
//!
//! 1. the targets' poses `f_m_oi(t)` and the camera pose `f_m_c` give
//!    `c_m_oi`; every tracked image point is projected (true camera) and
//!    the run stops with [`Outcome::FeatureLeftImage`] if one leaves the
//!    image or goes behind the camera;
//! 2. with `[pose] source = "estimated"` the pose of every target a 3D
//!    feature uses is estimated from its noisy image points (the run stops
//!    with [`Outcome::PoseLost`] when it cannot be); the features are
//!    measured (true projection → pixels → noise →
//!    metres through the intrinsics the controller believes) and stacked in
//!    the task; with `feed_forward = "known"` they are re-measured with the
//!    targets at `t ± h` to get `∂e/∂t`;
//! 3. the control law computes the command (camera screw, or `q̇` through
//!    the robot's camera Jacobian `c_J`), with the `[[secondary]]` tasks
//!    projected onto the null space of the visual task
//!    (`Servo::compute_with_secondary`; the large projector: `law.rs`);
//!    with features on several `level`s, the strict-priority stack of
//!    `stack.rs`;
//! 4. the row is recorded: the command's camera screw `v`, the pose
//!    `c_m_o` *before* the motion, `s`, `e`;
//! 5. the robot applies the command for `dt` (its limits scale the whole
//!    command), and the applied camera screw `a` completes the row;
//! 6. stop tests, in this order: converged (`‖e‖ < stop_error`), local
//!    minimum (`e ≠ 0` but `L̂⁺e ≈ 0`), diverged (`‖e‖ > divergence_error`),
//!    joint limit reached; after `max_iterations` rows, iteration limit.

mod builder;
mod camera_loop;
mod contour;
mod estimation;
mod joint_space;
mod law;
mod measure;
mod measure_relations;
mod outcome;
mod polar_signature;
pub(crate) mod pose_source;
mod record;
mod secondary;
mod stack;
mod start;
mod world;
mod zoom;

pub use builder::{FeatureSource, SimulationBuilder};
pub use camera_loop::{CameraLoop, ImageMeasurements, Lost};
pub use outcome::{OSCILLATION_WINDOW, Outcome};
use outcome::{OscillationDetector, gain_note};
pub use record::{ImagePointRecord, Recording, Row, RowView};
pub use world::{Cameras, Geometry};

use crate::{
    Command, Robot, SimError, Target,
    scenario::{FeedForwardSpec, Scenario},
};
use measure::{CompiledFeature, View};
use nalgebra::{DMatrix, Point3};
use secondary::Secondaries;
use vservo_core::{
    Pose,
    control::{Mounting, Servo, Task},
    testing::Lcg,
};

/// What to keep of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Keep every row (trajectory, image points).
    pub record: bool,
    /// Also compute, each iteration, the smallest eigenvalue of `L̂⁺L`
    /// (stability analysis; costs an eigen-decomposition per iteration).
    pub analysis: bool,
    /// Camera in the loop: keep the rendered frame of every `N`-th
    /// iteration (and always the last one) in [`RunResult::frames`]; 0
    /// keeps none. At most [`MAX_FRAMES`] frames may be asked for.
    pub frames_every: usize,
}

/// The largest number of frames a run keeps (`max_iterations /
/// frames_every`), about 300 MB of 640x480 frames.
pub const MAX_FRAMES: usize = 1000;

/// A rendered frame kept by a camera-in-the-loop run.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The iteration it was rendered at.
    pub iteration: usize,
    /// The image (true camera, with the `[image]` noise, blur and
    /// illumination).
    pub image: vservo_image::GrayImage,
    /// What the tracker measured on it (pixels): the dots' centres, or the
    /// region's centre of gravity; the last good measurement when the
    /// track was lost on this frame.
    pub marks: Vec<[f64; 2]>,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Number of iterations (recorded rows).
    pub iterations: usize,
    /// `‖e‖` at the last iteration.
    pub final_error: f64,
    /// `c_m_o` (target 0) after the last motion.
    pub final_c_m_o: Pose,
    /// Why it stopped, in words.
    pub message: String,
    /// Every row, when [`RunOptions::record`] was set.
    pub recording: Option<Recording>,
    /// With `run_through_local_minimum`: the first iteration found in a
    /// local minimum (`L̂⁺e ≈ 0`, `e ≠ 0`), if any.
    pub local_minimum_at: Option<usize>,
    /// With `run_through_local_minimum`: how many iterations were in one.
    pub local_minimum_iterations: usize,
    /// The robot started at a singular configuration (its singularity
    /// measure, below the robot's threshold: for an arm the manipulability
    /// `√det(J Jᵀ)`); `None` for a regular start. The run goes on (the
    /// pseudo-inverse drops the lost direction), and the report says so.
    pub singular_start: Option<crate::robot::Singularity>,
    /// The frames [`RunOptions::frames_every`] asked for (camera in the
    /// loop), in order; the last is the last frame rendered.
    pub frames: Vec<Frame>,
}

/// A scenario made runnable: robot, targets, features, task and control
/// law, all built once.
pub struct Simulation {
    scenario: Scenario,
    cams: Cameras,
    geometry: Vec<Geometry>,
    targets: Vec<Target>,
    o0_m_oi: Vec<Pose>,
    eye_to_hand: bool,
    robot: Box<dyn Robot + Send>,
    features: Vec<CompiledFeature>,
    custom: Vec<Box<dyn FeatureSource>>,
    desired_c_m_o: Vec<Pose>,
    tracked: Vec<(usize, Point3<f64>)>,
    task: Task,
    task_ff: Task,
    servo: Servo,
    /// The priority stack, when the features are on several levels.
    stack: Option<stack::StackLaw>,
    secondary: Option<Secondaries>,
    jacobian: DMatrix<f64>,
    rng: Lcg,
    c_m_o: Vec<Pose>,
    scratch_c_m_o: Vec<Pose>,
    de_dt: Vec<f64>,
    pose_source: Option<pose_source::PoseSource>,
    estimated_c_m_o: Vec<Pose>,
    camera: Option<CameraLoop>,
    /// The arm with the estimated hand-eye transform (`estimated_e_m_c`)
    /// or camera placement (`estimated_f_m_c`), whose `c_J` the law uses.
    controller_arm: Option<Box<dyn Robot + Send>>,
    estimation: Option<estimation::Estimation>,
    large: Option<law::LargeProjection>,
    /// The free camera's zoom (`[robot] zoom`).
    zoom: Option<zoom::Zoom>,
}

impl Simulation {
    /// Builds the simulation of a scenario from its `[initial]` pose, with
    /// the robot its `[robot]` table describes.
    ///
    /// The scenario is validated first ([`Scenario::validate`]), so that one
    /// built in code with a bad target index, an unknown component name or
    /// an out-of-range value is a [`SimError::Scenario`], never a panic.
    pub fn new(scenario: &Scenario) -> Result<Self, SimError> {
        Self::builder(scenario).build()
    }

    /// As [`new`](Self::new) from another initial pose `c_m_o` (sweeps).
    pub fn with_initial_pose(scenario: &Scenario, c_m_o: &Pose) -> Result<Self, SimError> {
        Self::builder(scenario).initial_pose(*c_m_o).build()
    }

    /// A builder: the scenario with, optionally, another initial pose, the
    /// user's own robot and the user's own features.
    pub fn builder(scenario: &Scenario) -> SimulationBuilder<'_> {
        SimulationBuilder::new(scenario)
    }

    /// The scenario being simulated.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The cameras (true and estimated) and the image size.
    pub fn cameras(&self) -> &Cameras {
        &self.cams
    }

    /// The camera in the loop (`[image] render = true`), with its last
    /// frame and the taught (desired) measurements.
    pub fn camera_loop(&self) -> Option<&CameraLoop> {
        self.camera.as_ref()
    }

    /// Number of tracked image points (columns of `image_points.csv`).
    pub fn tracked_points(&self) -> usize {
        self.tracked.len()
    }

    /// The pixel positions of the tracked points at the desired pose.
    pub fn desired_image_points(&self) -> Vec<Option<[f64; 2]>> {
        self.tracked
            .iter()
            .map(|(i, p)| self.cams.project(&self.desired_c_m_o[*i].transform_point(p)).ok().map(|(u, v)| [u, v]))
            .collect()
    }

    fn target_poses(&self, t: f64, out: &mut [Pose]) -> Result<(), SimError> {
        let c_m_f = self.robot.f_m_c().inverse();
        if self.eye_to_hand {
            let f_m_o = self.robot.carried_object().unwrap_or_default();
            for (o, o0_m_oi) in out.iter_mut().zip(&self.o0_m_oi) {
                *o = c_m_f * f_m_o * *o0_m_oi;
            }
        } else {
            for (o, target) in out.iter_mut().zip(&self.targets) {
                *o = c_m_f * target.pose_at(t)?;
            }
        }
        Ok(())
    }

    fn measure(&mut self, which: MeasureInto) -> vservo_core::Result<()> {
        let sigma = self.scenario.noise.pixel_sigma;
        // The feed-forward term differentiates the features with the true
        // target motion: it uses the true poses.
        let (task, poses, pose) = match which {
            MeasureInto::Task if self.pose_source.is_some() => (&mut self.task, &self.c_m_o, &self.estimated_c_m_o),
            MeasureInto::Task => (&mut self.task, &self.c_m_o, &self.c_m_o),
            MeasureInto::FeedForward => (&mut self.task_ff, &self.scratch_c_m_o, &self.scratch_c_m_o),
        };
        task.clear();
        // The feed-forward term is a model of the target motion: exact.
        let image = self.camera.as_ref().filter(|_| which == MeasureInto::Task);
        let mut current = View {
            c_m_o: poses,
            pose,
            noise: (sigma > 0.0 && which == MeasureInto::Task).then_some((sigma, &mut self.rng)),
            image: image.map(|c| &c.current),
        };
        let mut desired = View {
            c_m_o: &self.desired_c_m_o,
            pose: &self.desired_c_m_o,
            noise: None,
            image: image.map(|c| &c.desired),
        };
        for f in &mut self.features {
            f.push(task, &self.geometry, &self.cams, &mut current, &mut desired)?;
        }
        for f in &mut self.custom {
            f.push(task, poses, &self.desired_c_m_o)?;
        }
        if let Some(values) = &self.scenario.desired.values {
            task.replace_desired_values(values)?;
        }
        match &mut self.zoom {
            Some(z) if which == MeasureInto::Task => z.finish_task(task, self.scenario.desired.values.is_none()),
            _ => Ok(()),
        }
    }

    /// The known target motion `∂e/∂t`: features re-measured with the
    /// targets at `t ± h` and the camera fixed.
    fn known_target_motion(&mut self, t: f64) -> Result<(), SimError> {
        const H: f64 = 1e-4;
        self.de_dt.clear();
        let mut poses = std::mem::take(&mut self.scratch_c_m_o);
        self.target_poses(t + H, &mut poses)?;
        self.scratch_c_m_o = poses;
        self.measure(MeasureInto::FeedForward)?;
        self.de_dt.extend_from_slice(self.task_ff.values());
        let mut poses = std::mem::take(&mut self.scratch_c_m_o);
        self.target_poses(t - H, &mut poses)?;
        self.scratch_c_m_o = poses;
        self.measure(MeasureInto::FeedForward)?;
        for (i, (d, m)) in self.de_dt.iter_mut().zip(self.task_ff.values()).enumerate() {
            let diff = *d - m;
            let diff = if self.task_ff.is_angle(i) { vservo_core::feature::wrap_angle(diff) } else { diff };
            *d = diff / (2.0 * H);
        }
        self.servo.set_target_motion(&self.de_dt)?;
        Ok(())
    }

    /// Runs the loop to its outcome.
    ///
    /// Error [`SimError::InvalidParameter`] when frames are asked for
    /// without the camera in the loop or beyond [`MAX_FRAMES`].
    pub fn run(&mut self, options: RunOptions) -> Result<RunResult, SimError> {
        let mut frames = Vec::new();
        if options.frames_every > 0 {
            if self.camera.is_none() {
                return Err(SimError::InvalidParameter {
                    what: "frames",
                    reason: "frames are rendered with the camera in the loop only ([image] render = true)",
                });
            }
            if self.scenario.max_iterations.checked_div(options.frames_every).is_some_and(|n| n > MAX_FRAMES) {
                return Err(SimError::InvalidParameter {
                    what: "frames",
                    reason: "more than MAX_FRAMES (1000) frames: keep every N-th frame with a larger N",
                });
            }
        }
        let start = self.robot.singularity();
        let mut minima = (None, 0);
        let mut result = self.run_loop(options, &mut frames, &mut minima)?;
        (result.local_minimum_at, result.local_minimum_iterations) = minima;
        if start.is_singular() {
            result.singular_start = Some(start);
            result.message.push_str(&format!(
                " (started at a singular configuration: measure {:.2e} < {:.2e})",
                start.measure, start.threshold
            ));
        }
        if options.frames_every > 0
            && let Some(cl) = &self.camera
            && frames.last().is_none_or(|f| f.iteration != cl.iteration())
        {
            frames.push(Frame { iteration: cl.iteration(), image: cl.frame().clone(), marks: cl.marks() });
        }
        result.frames = frames;
        Ok(result)
    }

    fn run_loop(
        &mut self,
        options: RunOptions,
        frames: &mut Vec<Frame>,
        minima: &mut (Option<usize>, usize),
    ) -> Result<RunResult, SimError> {
        let through = self.scenario.run_through_local_minimum;
        let dt = self.scenario.dt;
        let free = self.robot.mounting() == Mounting::FreeCamera;
        let zoom = usize::from(self.zoom.is_some());
        let (joints, inputs) = if free { (zoom, zoom) } else { (self.robot.joint_positions().len(), self.robot.dof()) };
        self.teach_zoom()?;
        let mut recording =
            options.record.then(|| Recording::new(self.scenario.max_iterations, joints, inputs, self.tracked.len()));
        if let (Some(rec), Some(stack)) = (&mut recording, &self.stack) {
            rec.levels = stack.row_levels();
        }
        let mut q_before = [0.0; crate::MAX_JOINTS];
        let known = self.scenario.control.feed_forward == FeedForwardSpec::Known;
        let mut last_error = f64::NAN;
        let mut final_c_m_o;
        let mut pixels: Vec<Option<[f64; 2]>> = vec![None; self.tracked.len()];
        let mut oscillation = OscillationDetector::new(64);
        for k in 0..self.scenario.max_iterations {
            let t = k as f64 * dt;
            if let Some(z) = &self.zoom {
                z.focus(&mut self.cams);
                q_before[0] = z.rho();
            }
            let mut poses = std::mem::take(&mut self.c_m_o);
            self.target_poses(t, &mut poses)?;
            self.c_m_o = poses;
            final_c_m_o = self.c_m_o[0];
            let finish =
                |outcome: Outcome, message: String, recording: Option<Recording>, e: f64, c_m_o: Pose| RunResult {
                    outcome,
                    iterations: k,
                    final_error: e,
                    final_c_m_o: c_m_o,
                    message,
                    recording,
                    local_minimum_at: None,
                    local_minimum_iterations: 0,
                    singular_start: None,
                    frames: Vec::new(),
                };
            // 1. Tracked points in the image.
            let mut left = None;
            for (j, (i, p)) in self.tracked.iter().enumerate() {
                let c_p = self.c_m_o[*i].transform_point(p);
                match self.cams.project(&c_p) {
                    Ok((u, v)) if self.cams.in_image(u, v) => pixels[j] = Some([u, v]),
                    Ok((u, v)) => {
                        pixels[j] = Some([u, v]);
                        left.get_or_insert_with(|| format!("point {j} left the image at ({u:.1}, {v:.1}) px"));
                    }
                    Err(e) => {
                        pixels[j] = None;
                        left.get_or_insert_with(|| format!("point {j} is lost: {e}"));
                    }
                }
            }
            // With the camera in the loop the tracker tells whether the
            // features are still seen.
            if let Some(cl) = &mut self.camera {
                let lost = cl.measure(k, &self.c_m_o, &self.cams)?;
                let kept = options.frames_every > 0 && k % options.frames_every == 0;
                if kept {
                    frames.push(Frame { iteration: k, image: cl.frame().clone(), marks: cl.marks() });
                }
                if let Err(lost) = lost {
                    return Ok(finish(
                        Outcome::TrackLost,
                        format!("{} at iteration {k}", lost.reason),
                        recording,
                        last_error,
                        final_c_m_o,
                    ));
                }
                let mut previous = usize::MAX;
                let mut index = 0;
                for (j, (i, _)) in self.tracked.iter().enumerate() {
                    if *i != previous {
                        (previous, index) = (*i, 0);
                    }
                    if let Some(&(u, v)) = cl.dots_of(*i).get(index) {
                        pixels[j] = Some([u, v]);
                    }
                    index += 1;
                }
            } else if let Some(message) = left {
                return Ok(finish(
                    Outcome::FeatureLeftImage,
                    format!("{message} at iteration {k}"),
                    recording,
                    last_error,
                    final_c_m_o,
                ));
            }
            // 2. Pose estimation, then features.
            if let Some(src) = &mut self.pose_source {
                let sigma = self.scenario.noise.pixel_sigma;
                let mut noise = (sigma > 0.0).then_some((sigma, &mut self.rng));
                if let Err(e) =
                    src.estimate(&self.cams, &self.c_m_o, &self.desired_c_m_o, &mut noise, &mut self.estimated_c_m_o)
                {
                    return Ok(finish(
                        Outcome::PoseLost,
                        format!("the pose cannot be estimated at iteration {k}: {e}"),
                        recording,
                        last_error,
                        final_c_m_o,
                    ));
                }
            }
            if let Err(e) = self.measure(MeasureInto::Task) {
                return Ok(finish(
                    Outcome::FeatureLeftImage,
                    format!("a feature cannot be measured at iteration {k}: {e}"),
                    recording,
                    last_error,
                    final_c_m_o,
                ));
            }
            if known {
                self.known_target_motion(t)?;
            }
            self.supply_estimate()?;
            // 3. Control law.
            let law::LawOutput { e_norm, v, local_minimum, condition, rank, secondary_cost } =
                self.control_law(recording.is_some())?;
            last_error = e_norm;
            let min_eig = if options.analysis { self.stability_margin() } else { None };
            // 5. Robot motion.
            for (b, q) in q_before.iter_mut().zip(self.robot.joint_positions()) {
                *b = *q;
            }
            let report = {
                let command = if free {
                    Command::CameraScrew(v)
                } else {
                    Command::Joints(law::command(&self.stack, &self.large, &self.servo))
                };
                self.robot.step(&command, dt)?
            };
            self.report_applied_scale(report.saturation)?;
            if let Some(sec) = &mut self.secondary {
                sec.advance(&report.applied_camera_screw, dt);
            }
            if let Some(est) = &mut self.estimation {
                est.applied(&report.applied_camera_screw);
            }
            let mut q_dot = [0.0; crate::MAX_JOINTS];
            let mut zoom_bound = false;
            if !free {
                for (a, c) in q_dot.iter_mut().zip(law::command(&self.stack, &self.large, &self.servo)) {
                    *a = c * report.saturation;
                }
                self.set_measured_velocity(&q_dot[..inputs])?;
            } else {
                zoom_bound = self.free_camera_step(&report, &mut q_dot, dt)?;
            }
            // 4. Record.
            if let Some(r) = &mut recording {
                r.push(record::Sample {
                    row: Row {
                        iter: k,
                        time: t,
                        e_norm,
                        commanded: v,
                        applied: report.applied_camera_screw,
                        c_m_o: self.c_m_o[0],
                        condition,
                        rank,
                        stability_margin: min_eig,
                        secondary_cost,
                    },
                    task: &self.task,
                    q: &q_before[..joints],
                    q_dot: &q_dot[..inputs],
                    pixels: &pixels,
                });
            }
            // 6. Stop tests.
            if local_minimum && through {
                minima.0.get_or_insert(k);
                minima.1 += 1;
            }
            let outcome = if e_norm < self.scenario.stop_error {
                Some((
                    Outcome::Converged,
                    format!("‖e‖ = {e_norm:.3e} < {:.1e} at iteration {k}", self.scenario.stop_error),
                ))
            } else if local_minimum && !through {
                Some((
                    Outcome::LocalMinimum,
                    format!("‖e‖ = {e_norm:.3e} but L̂⁺e ≈ 0 (rank {rank}, velocity {:.2e}) at iteration {k}", v.norm()),
                ))
            } else if !e_norm.is_finite() {
                Some((Outcome::Diverged, format!("‖e‖ is not finite ({e_norm}) at iteration {k}")))
            } else if e_norm > self.scenario.divergence_error {
                Some((
                    Outcome::Diverged,
                    format!("‖e‖ = {e_norm:.3e} exceeded {:.1e} at iteration {k}", self.scenario.divergence_error),
                ))
            } else if oscillation.observe(self.task.error(), e_norm) {
                Some((
                    Outcome::Oscillation,
                    format!(
                        "the error flipped direction at each of the last {OSCILLATION_WINDOW} iterations without decreasing (‖e‖ = {e_norm:.3e}) at iteration {k}{}",
                        gain_note(&self.scenario)
                    ),
                ))
            } else {
                report
                    .joint_limit_reached()
                    .map(|j| (Outcome::JointLimit, format!("joint {j} reached its limit at iteration {k}")))
                    .or_else(|| {
                        zoom_bound
                            .then(|| (Outcome::JointLimit, format!("the zoom reached its bound at iteration {k}")))
                    })
            };
            if let Some((outcome, message)) = outcome {
                let mut next = std::mem::take(&mut self.c_m_o);
                self.target_poses(t + dt, &mut next)?;
                let c_m_o = next[0];
                self.c_m_o = next;
                return Ok(RunResult {
                    outcome,
                    iterations: k + 1,
                    final_error: e_norm,
                    final_c_m_o: c_m_o,
                    message,
                    recording,
                    local_minimum_at: None,
                    local_minimum_iterations: 0,
                    singular_start: None,
                    frames: Vec::new(),
                });
            }
        }
        let mut next = std::mem::take(&mut self.c_m_o);
        self.target_poses(self.scenario.max_iterations as f64 * dt, &mut next)?;
        let c_m_o = next[0];
        self.c_m_o = next;
        Ok(RunResult {
            outcome: Outcome::IterationLimit,
            iterations: self.scenario.max_iterations,
            final_error: last_error,
            final_c_m_o: c_m_o,
            message: format!("{} iterations, ‖e‖ = {last_error:.3e}", self.scenario.max_iterations),
            recording,
            local_minimum_at: None,
            local_minimum_iterations: 0,
            singular_start: None,
            frames: Vec::new(),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum MeasureInto {
    Task,
    FeedForward,
}
