//! The built-in "calibrate then servo" study (issue #14, item 5): render
//! views of a chessboard, detect its corners, calibrate the camera, then
//! servo a UR5e with the camera on its flange by IBVS and PBVS with
//!
//! 1. the true camera and the true hand-eye transform `e_m_c`,
//! 2. the calibrated camera and the true `e_m_c`,
//! 3. the calibrated camera and a perturbed estimate `ê_m_c`,
//!
//! and compare the final poses with the true goal.
//!
//! The task is a flange pose relative to the target, `o_m_e*` (where a
//! tool on the flange must end). The controller turns it into the desired
//! camera pose through its hand-eye estimate, `ĉ*_m_o = (o_m_e* ê_m_c)⁻¹`,
//! and its camera Jacobian is `c_V_e(ê_m_c⁻¹) e_J_e`. With the perturbation
//! `ê_m_c = δ · e_m_c` (`δ` a rotation of `hand_eye_error_deg` about
//! `(1, 1, 0)/√2` and a translation of `hand_eye_error_mm` along `z`), a
//! run that reaches `ĉ*_m_o` exactly leaves the flange at
//! `o_m_e = o_m_e* · δ`: a rotation error of exactly `hand_eye_error_deg`
//! and a translation error of exactly `hand_eye_error_mm`
//! ([`ServoRun::predicted_flange_error`]), whatever the intrinsics.
//!
//! The true camera has no distortion (the simulator's controller-side
//! camera, `[noise] estimated_camera`, carries `(px, py, u0, v0)` only and
//! keeps the true distortion), and the calibration estimates
//! `(px, py, u0, v0)`.
//!
//! IBVS takes its desired image from the true projection of the goal
//! (teach by showing), so intrinsic errors do not move its end point; PBVS
//! estimates the pose from the image (`[pose] source = "estimated"`,
//! VVS) through the calibrated intrinsics, so it ends where those put it.

use crate::Result;
use crate::core::camera::PinholeCamera;
use crate::core::geometry::velocity_twist;
use crate::image::GrayImage;
use crate::image::grid::{ChessboardParams, detect_chessboard};
use crate::image::render::{RenderSettings, Renderer, Shape};
use crate::sim::runner::{Outcome, RunOptions, Simulation};
use crate::sim::scenario::Scenario;
use crate::sim::{Command, CommandFrame, JointLimit, Mounting, Robot, SerialArm, Singularity, StepReport};
use crate::vision::calibration::{Calibration, CalibrationOptions, DistortionModel, PlanarView, calibrate_camera};
use crate::{Pose, ThetaU};
use nalgebra::{DMatrix, Matrix6, Point2, Rotation3, Vector3};

/// Image width of the study's camera, pixels.
pub const WIDTH: u32 = 640;
/// Image height of the study's camera, pixels.
pub const HEIGHT: u32 = 480;
/// Inner corners of the study's chessboard along its `X` (and `Y`).
pub const BOARD_CORNERS: (u32, u32) = (8, 5);
/// Side of a chessboard square, metres.
pub const BOARD_SQUARE: f64 = 0.03;

/// Options of [`calibrate_then_servo`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    /// Standard deviation of the renderer's additive noise, grey levels
    /// (default 1; contrast 190).
    pub noise_grey: f64,
    /// Standard deviation of the renderer's Gaussian blur, pixels (default
    /// 0.7).
    pub blur_px: f64,
    /// Rotation error of the hand-eye estimate of run 3, degrees (default 1).
    pub hand_eye_error_deg: f64,
    /// Translation error of the hand-eye estimate of run 3, millimetres
    /// (default 5).
    pub hand_eye_error_mm: f64,
    /// Seed of the image noise (view `k` uses `seed + k`).
    pub seed: u64,
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self { noise_grey: 1.0, blur_px: 0.7, hand_eye_error_deg: 1.0, hand_eye_error_mm: 5.0, seed: 1 }
    }
}

/// The control law of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// 4-point IBVS, `L = current`.
    Ibvs,
    /// PBVS `s = (cd_t_c, θu)` on the pose estimated by VVS from the image.
    Pbvs,
}

/// What the controller believes in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Belief {
    /// True intrinsics, true `e_m_c`.
    Truth,
    /// Calibrated intrinsics, true `e_m_c`.
    Calibrated,
    /// Calibrated intrinsics, perturbed `ê_m_c`.
    CalibratedPerturbedHandEye,
}

impl Belief {
    /// Short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Belief::Truth => "true camera",
            Belief::Calibrated => "calibrated",
            Belief::CalibratedPerturbedHandEye => "calibrated + hand-eye error",
        }
    }
}

/// One closed-loop run of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoRun {
    /// Control law.
    pub law: Law,
    /// Controller's camera and hand-eye transform.
    pub belief: Belief,
    /// How the run ended.
    pub outcome: Outcome,
    /// Iterations.
    pub iterations: usize,
    /// Final `‖e‖` (task units: normalised coordinates for IBVS, m and rad
    /// for PBVS).
    pub final_feature_error: f64,
    /// Final camera pose error against the true goal `c*_m_o`:
    /// translation (m) and rotation angle (rad) of `c*_m_o · c_m_o⁻¹`.
    pub camera_error: (f64, f64),
    /// Final flange pose error against the task `o_m_e*`: translation (m)
    /// and rotation angle (rad) of `o_m_e*⁻¹ · o_m_e`.
    pub flange_error: (f64, f64),
    /// The flange error a run reaching its own goal exactly would have:
    /// `(hand_eye_error_mm / 1000, hand_eye_error_deg in rad)` for run 3,
    /// `(0, 0)` otherwise.
    pub predicted_flange_error: (f64, f64),
}

/// Result of [`calibrate_then_servo`].
#[derive(Debug, Clone)]
pub struct StudyReport {
    /// The true camera.
    pub truth: PinholeCamera,
    /// The calibration from the detected corners.
    pub calibration: Calibration,
    /// Views rendered.
    pub views_rendered: usize,
    /// Indices of the rendered views whose board was detected (and used).
    pub views_used: Vec<usize>,
    /// The six runs: IBVS then PBVS, each for [`Belief::Truth`],
    /// [`Belief::Calibrated`], [`Belief::CalibratedPerturbedHandEye`].
    pub runs: Vec<ServoRun>,
}

/// The study's true camera: `px = 800, py = 790, u0 = 322, v0 = 241`,
/// no distortion, 640 × 480.
pub fn true_camera() -> Result<PinholeCamera> {
    Ok(PinholeCamera::new(800.0, 790.0, 322.0, 241.0)?)
}

/// The study's true hand-eye transform `e_m_c` (camera 8 cm in front of
/// the flange, 5 cm aside, turned 90° about the flange axis).
pub fn true_e_m_c() -> Pose {
    Pose::from_translation_tu_deg([0.05, 0.0, 0.08], [0.0, 0.0, 90.0])
}

/// The chessboard of the study ([`BOARD_CORNERS`] inner corners, dark
/// square at the origin so that the detector's origin is the board's
/// first inner corner at `(0, 0)`).
pub fn board() -> Shape {
    let (cols, rows) = BOARD_CORNERS;
    Shape::Chessboard {
        origin: Point2::new(-BOARD_SQUARE, -BOARD_SQUARE),
        square: BOARD_SQUARE,
        cols: cols + 1,
        rows: rows + 1,
        dark: 30.0,
        light: 220.0,
    }
}

/// The `c_m_o` of the 8 calibration views: the board centre 0.5 m in front
/// of the camera, tilted 0.3–0.5 rad about various in-plane axes.
pub fn view_poses() -> Vec<Pose> {
    let (cols, rows) = BOARD_CORNERS;
    let centre = Vector3::new(BOARD_SQUARE * f64::from(cols - 1) / 2.0, BOARD_SQUARE * f64::from(rows - 1) / 2.0, 0.0);
    let tilts =
        [(0.45, 0.1), (-0.4, 0.3), (0.2, -0.45), (0.35, 0.35), (-0.3, -0.4), (0.1, 0.5), (-0.45, 0.0), (0.0, -0.4)];
    tilts
        .iter()
        .enumerate()
        .map(|(k, &(a, b))| {
            let r = Rotation3::new(Vector3::new(a, b, 0.15 * k as f64));
            Pose::from_parts(Vector3::new(0.0, 0.0, 0.5) - r * centre, r)
        })
        .collect()
}

/// Renders the calibration views of [`view_poses`] with `opts`' blur and
/// noise (view `k` seeded with `opts.seed + k`).
///
/// Errors: [`crate::Error::Image`] for a negative or non-finite blur or noise.
pub fn render_views(opts: &StudyOptions) -> Result<Vec<GrayImage>> {
    let camera = true_camera()?;
    let settings =
        RenderSettings { blur_sigma: opts.blur_px, noise_sigma: opts.noise_grey, ..RenderSettings::default() };
    let shape = [board()];
    view_poses()
        .iter()
        .enumerate()
        .map(|(k, pose)| {
            let mut img = GrayImage::new(WIDTH, HEIGHT)?;
            Renderer::new(settings, opts.seed.wrapping_add(k as u64))?.render(&shape, &camera, pose, &mut img)?;
            Ok(img)
        })
        .collect()
}

/// Detects the board in `images` and calibrates `(px, py, u0, v0)`
/// (no distortion model: the study's camera has none). Returns the
/// calibration and the indices of the images whose board was found.
///
/// Errors: [`crate::Error::Vision`] when fewer than 3 boards are found or the
/// calibration fails.
pub fn calibrate_images(images: &[GrayImage]) -> Result<(Calibration, Vec<usize>)> {
    let (cols, rows) = BOARD_CORNERS;
    let mut views = Vec::new();
    let mut used = Vec::new();
    for (k, img) in images.iter().enumerate() {
        if let Ok(d) = detect_chessboard(img, &ChessboardParams::new(cols, rows)) {
            views.push(PlanarView { object: d.object_points(BOARD_SQUARE), pixels: d.corners });
            used.push(k);
        }
    }
    let opts = CalibrationOptions { distortion: DistortionModel::None, ..CalibrationOptions::default() };
    Ok((calibrate_camera(&views, WIDTH, HEIGHT, &opts)?, used))
}

/// The whole study: [`render_views`], [`calibrate_images`], then the six
/// runs of the module documentation.
///
/// Errors: [`crate::Error::Sim`] for a non-finite hand-eye error (checked
/// first); those of [`render_views`] and [`calibrate_images`]; those of the
/// simulation.
pub fn calibrate_then_servo(opts: &StudyOptions) -> Result<StudyReport> {
    if !(opts.hand_eye_error_deg.is_finite() && opts.hand_eye_error_mm.is_finite()) {
        return Err(crate::sim::SimError::NonFinite { what: "hand-eye error of the study" }.into());
    }
    let images = render_views(opts)?;
    let (calibration, views_used) = calibrate_images(&images)?;
    let truth = true_camera()?;
    let mut runs = Vec::new();
    for law in [Law::Ibvs, Law::Pbvs] {
        for belief in [Belief::Truth, Belief::Calibrated, Belief::CalibratedPerturbedHandEye] {
            let cam = if belief == Belief::Truth { truth } else { calibration.camera };
            let (deg, mm) = match belief {
                Belief::CalibratedPerturbedHandEye => (opts.hand_eye_error_deg, opts.hand_eye_error_mm),
                _ => (0.0, 0.0),
            };
            runs.push(servo(law, belief, &cam, deg, mm)?);
        }
    }
    Ok(StudyReport { truth, calibration, views_rendered: images.len(), views_used, runs })
}

/// The hand-eye perturbation `δ` (left factor: `ê_m_c = δ · e_m_c`).
pub fn hand_eye_perturbation(deg: f64, mm: f64) -> Pose {
    let axis = Vector3::new(1.0, 1.0, 0.0).normalize() * deg.to_radians();
    Pose::new(Vector3::new(0.0, 0.0, mm / 1000.0), ThetaU(axis))
}

/// The true goal of the camera, `c*_m_o` (the board 0.6 m ahead, facing
/// the camera).
fn true_desired() -> Pose {
    Pose::from_translation_tu_deg([0.0, 0.0, 0.6], [0.0, 0.0, 0.0])
}

fn servo(law: Law, belief: Belief, cam: &PinholeCamera, deg: f64, mm: f64) -> Result<ServoRun> {
    let e_m_c = true_e_m_c();
    let e_m_c_hat = hand_eye_perturbation(deg, mm) * e_m_c;
    let o_m_e_goal = true_desired().inverse() * e_m_c.inverse();
    let cd_hat = (o_m_e_goal * e_m_c_hat).inverse();
    let text = scenario_text(law, cam, &cd_hat);
    let scenario = Scenario::from_toml(&text, "calibrate-then-servo")?;
    let mut arm = SerialArm::ur5e().with_camera(e_m_c)?;
    arm.set_joint_positions(&Q0_DEG.map(f64::to_radians))?;
    let robot = BelievedArm::new(arm, &e_m_c_hat)?;
    let result = Simulation::builder(&scenario).robot(robot).build()?.run(RunOptions::default())?;
    let c_m_o = result.final_c_m_o;
    let split = |p: Pose| (p.translation.norm(), p.theta_u().0.norm());
    let camera_error = split(true_desired() * c_m_o.inverse());
    let o_m_e = c_m_o.inverse() * e_m_c.inverse();
    let flange_error = split(o_m_e_goal.inverse() * o_m_e);
    let predicted_flange_error = (mm.abs() / 1000.0, deg.abs().to_radians());
    Ok(ServoRun {
        law,
        belief,
        outcome: result.outcome,
        iterations: result.iterations,
        final_feature_error: result.final_error,
        camera_error,
        flange_error,
        predicted_flange_error,
    })
}

/// Initial joints of the UR5e, degrees (those of the built-in
/// `arm-eye-in-hand` scenario).
const Q0_DEG: [f64; 6] = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0];

fn scenario_text(law: Law, cam: &PinholeCamera, cd_m_o: &Pose) -> String {
    let t = cd_m_o.translation;
    let tu = cd_m_o.theta_u().0.map(f64::to_degrees);
    let (features, pose) = match law {
        Law::Ibvs => ("[[feature]]\nkind = \"point\"\n", ""),
        Law::Pbvs => (
            "[[feature]]\nkind = \"translation\"\ntranslation = \"cd_t_c\"\n\n\
             [[feature]]\nkind = \"theta-u\"\nrotation = \"cd_R_c\"\n",
            "[pose]\nsource = \"estimated\"\nmethod = \"vvs\"\n",
        ),
    };
    format!(
        "name = \"calibrate-then-servo\"\ndt = 0.04\nmax_iterations = 2000\nstop_error = 1e-7\n\n\
         [camera]\nmodel = \"pinhole\"\npx = 800.0\npy = 790.0\nu0 = 322.0\nv0 = 241.0\nwidth = {WIDTH}\nheight = {HEIGHT}\n\n\
         [robot]\nkind = \"arm\"\nmodel = \"ur5e\"\nq0_deg = [0.0, -100.0, 100.0, -90.0, -90.0, 0.0]\n\n\
         [initial]\nt = [0.06, -0.04, 0.75]\ntu_deg = [8.0, -8.0, 25.0]\n\n\
         [desired]\nt = [{:?}, {:?}, {:?}]\ntu_deg = [{:?}, {:?}, {:?}]\n\n\
         [[target]]\nkind = \"points\"\npoints = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]\n\n\
         {features}\n[control]\ngain = 0.8\n\n\
         [noise]\nestimated_camera = {{ px = {:?}, py = {:?}, u0 = {:?}, v0 = {:?} }}\n\n{pose}",
        t.x, t.y, t.z, tu.x, tu.y, tu.z, cam.px, cam.py, cam.u0, cam.v0
    )
}

/// A serial arm whose controller-side camera Jacobian uses a hand-eye
/// estimate `ê_m_c` instead of the arm's true `e_m_c`:
/// `ĉ_J = c_V_e(ê_m_c⁻¹) e_J_e = c_V_e(ê_m_c⁻¹ · e_m_c) c_J` (Paul's
/// twist of the pose `ê_m_c⁻¹ · e_m_c`, exact for the velocity twist of a
/// composition). Everything else (motion, the camera pose the simulator
/// projects with) is the true arm's.
struct BelievedArm {
    arm: SerialArm,
    /// `c_V_e(ê_m_c⁻¹ · e_m_c)`, or `None` when the estimate is exact.
    correction: Option<Matrix6<f64>>,
}

impl BelievedArm {
    fn new(arm: SerialArm, e_m_c_hat: &Pose) -> Result<Self> {
        if !e_m_c_hat.is_finite() {
            return Err(crate::sim::SimError::NonFinite { what: "hand-eye estimate" }.into());
        }
        let c_hat_m_c = e_m_c_hat.inverse() * arm.e_m_c();
        let exact = c_hat_m_c.translation.norm() == 0.0 && c_hat_m_c.theta_u().0.norm() == 0.0;
        Ok(Self { arm, correction: (!exact).then(|| velocity_twist(&c_hat_m_c)) })
    }
}

impl Robot for BelievedArm {
    fn name(&self) -> &str {
        self.arm.name()
    }
    fn mounting(&self) -> Mounting {
        self.arm.mounting()
    }
    fn dof(&self) -> usize {
        self.arm.dof()
    }
    fn joint_positions(&self) -> &[f64] {
        self.arm.joint_positions()
    }
    fn set_joint_positions(&mut self, q: &[f64]) -> crate::sim::Result<()> {
        self.arm.set_joint_positions(q)
    }
    fn joint_limits(&self) -> &[JointLimit] {
        self.arm.joint_limits()
    }
    fn accepts(&self, frame: CommandFrame) -> bool {
        self.arm.accepts(frame)
    }
    fn step(&mut self, command: &Command<'_>, dt: f64) -> crate::sim::Result<StepReport> {
        self.arm.step(command, dt)
    }
    fn f_m_c(&self) -> Pose {
        self.arm.f_m_c()
    }
    fn camera_jacobian(&self, out: &mut DMatrix<f64>) -> crate::sim::Result<()> {
        self.arm.camera_jacobian(out)?;
        if let Some(m) = &self.correction {
            let corrected = m * &*out;
            out.copy_from(&corrected);
        }
        Ok(())
    }
    fn singularity(&self) -> Singularity {
        self.arm.singularity()
    }
}
