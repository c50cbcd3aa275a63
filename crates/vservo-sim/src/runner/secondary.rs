//! The `[[secondary]]` tasks of a scenario, combined into one
//! [`SecondaryTask`] that the law projects (seed 000, "Hybrid tasks",
//! "Example of secondary tasks"): by `I − Ĵ⁺Ĵ`, or by the large projector
//! (`runner/law.rs`).

use super::joint_space::{camera_coordinates, camera_gradient};
use crate::{
    JointKind, MAX_JOINTS, Robot, SimError,
    scenario::{RobotSpec, SecondarySpec},
};
use vservo_core::{
    Pose, Screw,
    control::{AxialTrajectory, ConstantMotion, JointLimitAvoidance, SecondaryTask},
};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// How the configuration `q` moves with the control variables `u`
/// (`runner/joint_space.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
enum JointMap {
    /// `q̇ = u` (arms, pan-tilt heads).
    Identity,
    /// Unicycle `q = [x, y, θ(, pan)]`, `u = (v, ω(, ṗ))`.
    Unicycle,
    /// Free camera `q = (f_t_c, Rxyz)`, `u` the camera screw.
    FreeCamera,
}

/// Joint-limit avoidance on the coordinates of `q` with finite limits.
#[derive(Debug, Clone)]
struct Limits {
    task: JointLimitAvoidance,
    /// Indices in `q` of the limited coordinates.
    index: Vec<usize>,
    map: JointMap,
    /// `q` at the last observation (full).
    q: [f64; MAX_JOINTS],
    /// The camera pose at the last observation (free camera).
    f_m_c: Pose,
}

impl Limits {
    fn new(q: &[f64], lo: &[f64], hi: &[f64], map: JointMap, rho: f64) -> Result<Self, SimError> {
        let index: Vec<usize> = (0..q.len()).filter(|&i| lo[i].is_finite() && hi[i].is_finite()).collect();
        if index.is_empty() {
            return Err(SimError::InvalidParameter {
                what: "secondary task",
                reason: "joint-limit avoidance needs a coordinate with finite limits",
            });
        }
        let pick = |v: &[f64]| index.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let mut s = Self {
            task: JointLimitAvoidance::new(&pick(lo), &pick(hi), rho, 1.0)?,
            index,
            map,
            q: [0.0; MAX_JOINTS],
            f_m_c: Pose::identity(),
        };
        s.set(q, &Pose::identity())?;
        Ok(s)
    }

    fn set(&mut self, q: &[f64], f_m_c: &Pose) -> Result<(), SimError> {
        let n = q.len().min(MAX_JOINTS);
        self.q[..n].copy_from_slice(&q[..n]);
        self.f_m_c = *f_m_c;
        let mut sub = [0.0; MAX_JOINTS];
        for (s, &i) in sub.iter_mut().zip(&self.index) {
            *s = self.q[i];
        }
        self.task.set_joints(&sub[..self.index.len()])?;
        Ok(())
    }

    fn observe(&mut self, robot: &dyn Robot) -> Result<(), SimError> {
        let f_m_c = robot.f_m_c();
        if self.map == JointMap::FreeCamera {
            self.set(&camera_coordinates(&f_m_c), &f_m_c)
        } else {
            self.set(robot.joint_positions(), &f_m_c)
        }
    }

    /// `g_u = Gᵀ g_q` into `g` (`n` control variables).
    fn terms(&self, g: &mut [f64]) {
        let (mut sub, mut dsub) = ([0.0; MAX_JOINTS], [0.0; MAX_JOINTS]);
        let m = self.index.len();
        self.task.terms(&mut sub[..m], &mut dsub[..m]);
        let mut g_q = [0.0; MAX_JOINTS];
        for (&i, s) in self.index.iter().zip(&sub) {
            g_q[i] = *s;
        }
        g.fill(0.0);
        match self.map {
            JointMap::Identity => {
                let n = g.len();
                g.copy_from_slice(&g_q[..n]);
            }
            JointMap::Unicycle => {
                let th = self.q[2];
                g[0] = th.cos() * g_q[0] + th.sin() * g_q[1];
                g[1] = g_q[2];
                if g.len() > 2 {
                    g[2] = g_q[3];
                }
            }
            JointMap::FreeCamera => {
                let g6: [f64; 6] = std::array::from_fn(|i| g_q[i]);
                camera_gradient(&self.f_m_c, &g6, g);
            }
        }
    }
}

/// One secondary task with its weight.
#[derive(Debug, Clone)]
enum Item {
    /// Constant velocity along the optical axis (free camera).
    Axial(AxialTrajectory, f64),
    /// Joint-limit avoidance.
    Joints(Box<Limits>, f64),
    /// A constant desired motion of the control variables.
    Motion(ConstantMotion, f64),
}

/// Every secondary task of a scenario: the gradients and costs are the
/// weighted sums of the members' (`g_s = Σ w_i g_i`,
/// `∂g_s/∂t = Σ w_i ∂g_i/∂t`, `h_s = Σ w_i h_i`).
#[derive(Debug, Clone)]
pub(super) struct Secondaries {
    items: Vec<Item>,
    n: usize,
}

/// For each robot input of the scenario's `[robot]`: true when it is an
/// angular rate (given in °/s in `joint_velocity`).
fn angular_inputs(spec: &RobotSpec, n: usize) -> Vec<bool> {
    match spec {
        RobotSpec::Arm { model, .. } | RobotSpec::EyeToHand { model, .. } => match model.build() {
            Ok(arm) => arm.joints().iter().map(|j| j.kind() == JointKind::Revolute).collect(),
            Err(_) => vec![true; n],
        },
        RobotSpec::Unicycle { .. } => (0..n).map(|i| i > 0).collect(),
        RobotSpec::PanTilt { .. } | RobotSpec::FreeCamera { .. } => vec![true; n],
    }
}

impl Secondaries {
    /// From the scenario's `[[secondary]]` list, for a robot with `n`
    /// control variables (the camera screw, 6, for a free camera). `None`
    /// when the list is empty.
    pub(super) fn new(
        specs: &[SecondarySpec],
        robot_spec: &RobotSpec,
        robot: &dyn Robot,
        n: usize,
    ) -> Result<Option<Self>, SimError> {
        if specs.is_empty() {
            return Ok(None);
        }
        let free = matches!(robot.mounting(), vservo_core::control::Mounting::FreeCamera);
        let mut items = Vec::with_capacity(specs.len());
        for spec in specs {
            items.push(match spec {
                SecondarySpec::OpticalAxis { speed, weight } => {
                    if n != 6 {
                        return Err(SimError::InvalidParameter {
                            what: "secondary task",
                            reason: "motion along the optical axis needs the free camera (6 control variables)",
                        });
                    }
                    Item::Axial(AxialTrajectory::new(*speed)?, *weight)
                }
                SecondarySpec::JointLimits { activation, weight, min, max } => {
                    let limits = match (free, min, max) {
                        (true, Some(lo), Some(hi)) => {
                            let unit = |i: usize| if i < 3 { 1.0 } else { DEG };
                            let lo: Vec<f64> = lo.iter().enumerate().map(|(i, x)| x * unit(i)).collect();
                            let hi: Vec<f64> = hi.iter().enumerate().map(|(i, x)| x * unit(i)).collect();
                            let mut l = Limits::new(&[0.0; 6], &lo, &hi, JointMap::FreeCamera, *activation)?;
                            l.observe(robot)?;
                            l
                        }
                        (true, _, _) => {
                            return Err(SimError::InvalidParameter {
                                what: "secondary task",
                                reason: "joint-limit avoidance of the free camera needs min and max",
                            });
                        }
                        (false, _, _) => {
                            let q = robot.joint_positions();
                            let lo: Vec<f64> = robot.joint_limits().iter().map(|l| l.min).collect();
                            let hi: Vec<f64> = robot.joint_limits().iter().map(|l| l.max).collect();
                            let map = if q.len() == n {
                                JointMap::Identity
                            } else if matches!(robot_spec, RobotSpec::Unicycle { .. }) && q.len() == n + 1 {
                                JointMap::Unicycle
                            } else {
                                return Err(SimError::InvalidParameter {
                                    what: "secondary task",
                                    reason: "joint-limit avoidance needs one coordinate per input (or a unicycle)",
                                });
                            };
                            Limits::new(q, &lo, &hi, map, *activation)?
                        }
                    };
                    Item::Joints(Box::new(limits), *weight)
                }
                SecondarySpec::Motion { velocity, joint_velocity, weight } => {
                    let u2: Vec<f64> = match (velocity, joint_velocity) {
                        (Some(v), None) if n == 6 && free => {
                            v.iter().enumerate().map(|(i, x)| if i < 3 { *x } else { x * DEG }).collect()
                        }
                        (None, Some(q)) if q.len() == n && !free => {
                            let ang = angular_inputs(robot_spec, n);
                            q.iter().zip(ang).map(|(x, a)| if a { x * DEG } else { *x }).collect()
                        }
                        _ => {
                            return Err(SimError::InvalidParameter {
                                what: "secondary task",
                                reason: "a motion needs velocity (free camera) or joint_velocity (one value per robot input)",
                            });
                        }
                    };
                    Item::Motion(ConstantMotion::new(&u2)?, *weight)
                }
            });
        }
        Ok(Some(Self { items, n }))
    }

    /// Reads the robot state before the control law (joint positions, the
    /// camera pose).
    pub(super) fn observe(&mut self, robot: &dyn Robot) -> Result<(), SimError> {
        for item in &mut self.items {
            if let Item::Joints(task, _) = item {
                task.observe(robot)?;
            }
        }
        Ok(())
    }

    /// Integrates the applied camera screw over `dt` (the axial
    /// trajectory's travelled distance and time).
    pub(super) fn advance(&mut self, applied: &Screw, dt: f64) {
        for item in &mut self.items {
            if let Item::Axial(task, _) = item {
                task.advance(applied, dt);
            }
        }
    }
}

impl SecondaryTask for Secondaries {
    fn dim(&self) -> usize {
        self.n
    }

    fn terms(&self, g: &mut [f64], dg_dt: &mut [f64]) {
        g.fill(0.0);
        dg_dt.fill(0.0);
        let n = self.n.min(MAX_JOINTS).min(g.len()).min(dg_dt.len());
        let (mut gi, mut di) = ([0.0; MAX_JOINTS], [0.0; MAX_JOINTS]);
        for item in &self.items {
            di[..n].fill(0.0);
            let w = match item {
                Item::Axial(task, w) => {
                    task.terms(&mut gi[..n], &mut di[..n]);
                    *w
                }
                Item::Joints(task, w) => {
                    task.terms(&mut gi[..n]);
                    *w
                }
                Item::Motion(task, w) => {
                    task.terms(&mut gi[..n], &mut di[..n]);
                    *w
                }
            };
            for k in 0..n {
                g[k] += w * gi[k];
                dg_dt[k] += w * di[k];
            }
        }
    }

    fn cost(&self) -> f64 {
        self.items
            .iter()
            .map(|item| match item {
                Item::Axial(task, w) => w * task.cost(),
                Item::Joints(task, w) => w * task.task.cost(),
                Item::Motion(task, w) => w * task.cost(),
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Command, FreeCamera, PanTilt, Unicycle};
    use vservo_core::testing::Lcg;

    fn command(free: bool, u: &[f64]) -> Command<'_> {
        if free { Command::CameraScrew(Screw::from_column_slice(u)) } else { Command::Joints(u) }
    }

    /// The avoidance cost `h` of `limits` at the robot's state.
    fn cost(limits: &mut Limits, robot: &dyn Robot) -> f64 {
        limits.observe(robot).expect("finite");
        limits.task.cost()
    }

    /// `dh/dt = g_uᵀ u` along the robot's own motion: the cost after
    /// stepping the robot by `±u` for `h = 1e-6` s, centrally
    /// differenced, against the mapped gradient, at 100 states per robot
    /// with active limits (free camera: Rxyz; unicycle: heading and pan;
    /// pan-tilt: identity). Measured worst relative error below 1e-6.
    #[test]
    fn mapped_gradient_is_the_cost_rate_along_the_robot_motion() {
        let mut rng = Lcg::new(5);
        let h = 1e-6;
        for case in 0..300 {
            let (mut robot, mut limits): (Box<dyn Robot>, Limits) = match case % 3 {
                0 => {
                    let r = rng.vector3(1.0);
                    let pose = Pose::new(rng.vector3(0.3), vservo_core::ThetaU::new(r.x, r.y, r.z));
                    let robot = FreeCamera::new(pose).expect("pose");
                    let lo = [-0.1, -0.1, -0.1, -0.3, -0.3, -0.3];
                    let hi = [0.1, 0.1, 0.1, 0.3, 0.3, 0.3];
                    (Box::new(robot), Limits::new(&[0.0; 6], &lo, &hi, JointMap::FreeCamera, 0.45).expect("valid"))
                }
                1 => {
                    let mut robot = Unicycle::new();
                    let q = [rng.normal(), rng.normal(), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
                    robot.set_joint_positions(&q).expect("inside");
                    let lo: Vec<f64> = robot.joint_limits().iter().map(|l| l.min).collect();
                    let hi: Vec<f64> = robot.joint_limits().iter().map(|l| l.max).collect();
                    (Box::new(robot), Limits::new(&q, &lo, &hi, JointMap::Unicycle, 0.45).expect("valid"))
                }
                _ => {
                    let mut robot = PanTilt::new();
                    let q = [rng.range(-3.0, 3.0), rng.range(-1.5, 1.5)];
                    robot.set_joint_positions(&q).expect("inside");
                    let lo: Vec<f64> = robot.joint_limits().iter().map(|l| l.min).collect();
                    let hi: Vec<f64> = robot.joint_limits().iter().map(|l| l.max).collect();
                    (Box::new(robot), Limits::new(&q, &lo, &hi, JointMap::Identity, 0.45).expect("valid"))
                }
            };
            let n = if case % 3 == 0 { 6 } else { robot.dof() };
            let u: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            limits.observe(robot.as_ref()).expect("finite");
            let mut g = vec![0.0; n];
            limits.terms(&mut g);
            let rate: f64 = g.iter().zip(&u).map(|(a, b)| a * b).sum();
            robot.step(&command(case % 3 == 0, &u), h).expect("steps");
            let plus = cost(&mut limits, robot.as_ref());
            let back: Vec<f64> = u.iter().map(|x| -2.0 * x).collect();
            robot.step(&command(case % 3 == 0, &back), h).expect("steps");
            let minus = cost(&mut limits, robot.as_ref());
            let num = (plus - minus) / (2.0 * h);
            assert!((num - rate).abs() < 1e-5 * (1.0 + rate.abs()), "case {case}: {num} vs {rate}");
        }
    }
}
