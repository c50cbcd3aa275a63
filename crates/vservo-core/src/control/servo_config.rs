//! The configuration of a [`Servo`]: every option of the control law, and
//! its builder.

use super::{InteractionChoice, InverseMethod, Mounting, Saturation, Servo, TargetMotion, gain::Gain};
use crate::{Error, Result};

/// Everything that configures a [`Servo`]. Build it with
/// [`Servo::builder`] or fill the public fields and call [`Servo::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct ServoConfig {
    /// Which `L̂` to invert.
    pub interaction: InteractionChoice,
    /// How to invert `Ĵ = L̂ M`.
    pub inverse: InverseMethod,
    /// The gain `λ`.
    pub gain: Gain,
    /// Optional saturation (scales the whole command).
    pub saturation: Option<Saturation>,
    /// What the command is: camera screw or joint velocities.
    pub mounting: Mounting,
    /// Integral (PI) term `I_{k+1} = I_k + μ e_k` with this `μ` (per
    /// iteration), used as an estimate of `∂e/∂t`.
    pub integral: Option<f64>,
    /// Anti-windup by conditional integration: while the command is
    /// saturated (by `saturation`, scale < 1, or by the actuator, see
    /// [`Servo::report_applied_scale`]) the integral term is held, so a
    /// long saturated transient does not charge it and cause an overshoot
    /// once the command leaves saturation (Åström & Hägglund, *PID
    /// Controllers: Theory, Design and Tuning*, 1995, "Integrator
    /// windup"). Needs `integral`.
    pub anti_windup: bool,
    /// How the target motion `∂ê/∂t` is obtained.
    pub target_motion: TargetMotion,
    /// Control period `Δt` (s): needed by the estimated target motion and
    /// by the continuity term.
    pub period: Option<f64>,
    /// Rate `μ` (1/s) of the continuity term (continuous start and
    /// switches, Mansard & Chaumette 2007); `None` for none.
    pub continuity: Option<f64>,
    /// A local minimum is reported when `‖e‖ > error_tolerance` and the
    /// fraction of `e` in the range of `Ĵ` is below
    /// `local_minimum_tolerance`.
    pub local_minimum_tolerance: f64,
    /// See [`local_minimum_tolerance`](Self::local_minimum_tolerance).
    pub error_tolerance: f64,
}

impl Default for ServoConfig {
    fn default() -> Self {
        Self {
            interaction: InteractionChoice::Current,
            inverse: InverseMethod::default(),
            gain: Gain::default(),
            saturation: None,
            mounting: Mounting::FreeCamera,
            integral: None,
            anti_windup: false,
            target_motion: TargetMotion::Static,
            period: None,
            continuity: None,
            local_minimum_tolerance: 1e-4,
            error_tolerance: 1e-8,
        }
    }
}

impl ServoConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<()> {
        self.inverse.validate()?;
        self.gain.validate()?;
        if let Some(s) = &self.saturation {
            s.validate()?;
        }
        let positive = |what: &'static str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidParameter { what, reason: format!("must be finite and > 0, got {x}") })
            }
        };
        if let Some(mu) = self.integral {
            positive("integral gain", mu)?;
        }
        if self.anti_windup && self.integral.is_none() {
            return Err(Error::InvalidParameter {
                what: "anti-windup",
                reason: "it holds the integral term while saturated, and there is none".into(),
            });
        }
        if let Some(dt) = self.period {
            positive("control period", dt)?;
        }
        if let Some(mu) = self.continuity {
            positive("continuity rate", mu)?;
            if self.period.is_none() {
                return Err(Error::InvalidParameter {
                    what: "continuity rate",
                    reason: "the continuity term needs the control period".into(),
                });
            }
        }
        if let TargetMotion::Estimated(k) = &self.target_motion {
            k.validate()?;
            if self.period.is_none() {
                return Err(Error::InvalidParameter {
                    what: "target motion",
                    reason: "estimating the target motion needs the control period".into(),
                });
            }
        }
        positive("local-minimum tolerance", self.local_minimum_tolerance)?;
        if !(self.error_tolerance.is_finite() && self.error_tolerance >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "error tolerance",
                reason: format!("must be finite and ≥ 0, got {}", self.error_tolerance),
            });
        }
        Ok(())
    }
}

/// Builder of a [`Servo`] (every setting has a default: current `L`,
/// pseudo-inverse, `λ = 0.5`, free camera, no saturation).
#[derive(Debug, Clone, Default)]
pub struct ServoBuilder(pub(crate) ServoConfig);

impl ServoBuilder {
    /// Interaction-matrix choice.
    pub fn interaction(mut self, c: InteractionChoice) -> Self {
        self.0.interaction = c;
        self
    }
    /// Inverse method.
    pub fn inverse(mut self, m: InverseMethod) -> Self {
        self.0.inverse = m;
        self
    }
    /// Gain.
    pub fn gain(mut self, g: Gain) -> Self {
        self.0.gain = g;
        self
    }
    /// Constant gain `λ` (1/s).
    pub fn lambda(self, l: f64) -> Self {
        self.gain(Gain::Constant(l))
    }
    /// Saturation.
    pub fn saturation(mut self, s: Saturation) -> Self {
        self.0.saturation = Some(s);
        self
    }
    /// Mounting (output).
    pub fn mounting(mut self, m: Mounting) -> Self {
        self.0.mounting = m;
        self
    }
    /// Integral term with rate `μ` per iteration.
    pub fn integral(mut self, mu: f64) -> Self {
        self.0.integral = Some(mu);
        self
    }
    /// Holds the integral term while the command is saturated
    /// ([`ServoConfig::anti_windup`]).
    pub fn anti_windup(mut self, on: bool) -> Self {
        self.0.anti_windup = on;
        self
    }
    /// Target-motion handling.
    pub fn target_motion(mut self, t: TargetMotion) -> Self {
        self.0.target_motion = t;
        self
    }
    /// Control period `Δt` (s).
    pub fn period(mut self, dt: f64) -> Self {
        self.0.period = Some(dt);
        self
    }
    /// Continuous start and switches with rate `μ` (1/s).
    pub fn continuity(mut self, mu: f64) -> Self {
        self.0.continuity = Some(mu);
        self
    }
    /// Local-minimum tolerance.
    pub fn local_minimum_tolerance(mut self, tol: f64) -> Self {
        self.0.local_minimum_tolerance = tol;
        self
    }
    /// Validates and builds.
    pub fn build(self) -> Result<Servo> {
        Servo::new(self.0)
    }
}
