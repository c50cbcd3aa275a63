//! Settings that are valid but very likely to give a run that says
//! little: `vservo check` and `vservo run` print them as warnings.

use super::spec::{GainSpec, Scenario};

/// A warning about a valid scenario: the key and what to expect.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// Dotted key path (for instance `control.gain`).
    pub key: String,
    /// What the setting will do, in words.
    pub message: String,
}

/// `λ_max · dt`: the largest gain of the law (the constant `λ`, or `λ0` of
/// the adaptive gain, its value at `e = 0`) times the control period.
/// The error of `v = −λ L̂⁺ e` applied for `dt` decreases as
/// `e_{k+1} ≈ (1 − λ dt) e_k`, stable only for `λ dt < 2` (and without
/// overshoot for `λ dt ≤ 1`).
pub fn largest_gain_step(s: &Scenario) -> Option<f64> {
    let lambda = match s.control.gain {
        GainSpec::Constant(l) => l,
        GainSpec::Adaptive([l0, linf, _]) => l0.max(linf),
    };
    let g = lambda * s.dt;
    g.is_finite().then_some(g)
}

impl Scenario {
    /// The warnings of a valid scenario (none for the built-ins):
    /// `λ·dt ≥ 2` (discrete-time instability; the run ends in
    /// `oscillation` or `diverged`), `1 < λ·dt < 2` (the error overshoots
    /// at each step), and pixel or grey-level noise so large that the
    /// measurements are mostly noise.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut w = Vec::new();
        if let Some(g) = largest_gain_step(self) {
            if g >= 2.0 {
                w.push(Warning {
                    key: "control.gain".into(),
                    message: format!(
                        "λ·dt = {g:.3} ≥ 2: the discrete-time decrease e_k+1 = (1 − λ·dt) e_k is unstable; expect the outcome `oscillation` or `diverged` (use λ < {:.3} for dt = {})",
                        2.0 / self.dt,
                        self.dt
                    ),
                });
            } else if g > 1.0 {
                w.push(Warning {
                    key: "control.gain".into(),
                    message: format!(
                        "λ·dt = {g:.3} > 1: the error overshoots and changes sign at every iteration (stable, but not the exponential decrease of the continuous law)"
                    ),
                });
            }
        }
        let image_noise = self.image.as_ref().is_some_and(|i| i.noise_sigma > 0.0);
        if self.noise.seed != 0 && self.noise.pixel_sigma == 0.0 && !image_noise {
            w.push(Warning {
                key: "noise.seed".into(),
                message: "nothing in this scenario is random (no pixel_sigma, no [image] noise_sigma): the seed has no effect".into(),
            });
        }
        if let Some(image) = self.camera.image_size()
            && self.noise.pixel_sigma > 0.05 * f64::from(image.width.min(image.height))
        {
            w.push(Warning {
                key: "noise.pixel_sigma".into(),
                message: format!(
                    "{} px of noise on a {}x{} image: the measurements are mostly noise, ‖e‖ may never fall below the stop error",
                    self.noise.pixel_sigma, image.width, image.height
                ),
            });
        }
        if let Some(i) = &self.image
            && i.noise_sigma > 0.5 * (i.background - i.foreground).abs()
        {
            w.push(Warning {
                key: "image.noise_sigma".into(),
                message: format!(
                    "{} grey levels of noise against a contrast of {}: the trackers will lose the targets",
                    i.noise_sigma,
                    (i.background - i.foreground).abs()
                ),
            });
        }
        if self.control.projector.is_classical()
            && !self.secondary.is_empty()
            && matches!(self.robot, super::spec::RobotSpec::FreeCamera { .. })
        {
            let rows: usize = self.features.iter().map(|f| super::validate::task_rows(f, &self.targets)).sum();
            if rows >= 6 {
                w.push(Warning {
                    key: "secondary".into(),
                    message: format!(
                        "the visual task has {rows} rows: if it has rank 6, the classical projector I − Ĵ⁺Ĵ is zero and the [[secondary]] tasks do nothing; [control] projector = {{ large = [e0, e1] }} lets them act while ‖e‖ is large"
                    ),
                });
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(gain: &str) -> Scenario {
        let text = super::super::builtin::get("ibvs-4-points").expect("built in").text.replace("gain = 0.5", gain);
        Scenario::from_toml(&text, "t").expect("valid")
    }

    #[test]
    fn gains_beyond_the_discrete_time_limit_are_warned_about() {
        assert!(example("gain = 0.5").warnings().is_empty());
        // dt = 0.04: λ = 51 gives λ·dt = 2.04
        let w = example("gain = 51.0").warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].key, "control.gain");
        assert!(w[0].message.contains("2.040 ≥ 2"), "{}", w[0].message);
        let w = example("gain = 30.0").warnings();
        assert!(w[0].message.contains("overshoots"), "{}", w[0].message);
        let w = example("gain = { adaptive = [60.0, 0.4, 30.0] }").warnings();
        assert!(w[0].message.contains("2.400 ≥ 2"), "{}", w[0].message);
        let axis = example("gain = 0.5\n\n[[secondary]]\nkind = \"optical-axis\"\nspeed = 0.05\n").warnings();
        assert_eq!(axis.len(), 1);
        assert!(axis[0].key == "secondary" && axis[0].message.contains("8 rows"), "{axis:?}");
        for b in super::super::builtin::ALL {
            let s = Scenario::from_toml(b.text, b.name).expect("valid");
            assert!(s.warnings().is_empty(), "{}: {:?}", b.name, s.warnings());
        }
    }

    #[test]
    fn a_seed_with_nothing_random_is_warned_about() {
        let w = example("gain = 0.5\n[noise]\nseed = 4").warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert_eq!(w[0].key, "noise.seed");
        assert!(example("gain = 0.5\n[noise]\nseed = 4\npixel_sigma = 0.3").warnings().is_empty());
    }
}
