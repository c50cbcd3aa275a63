//! A minimal free-flying camera: the kinematic integrator of closed-loop
//! tests and simple simulations.

use crate::{Error, Pose, Result, Screw, geometry::exp_map};

/// The free-camera integrator: the camera pose `f_m_c` after the screw `v`
/// (camera frame, m/s and rad/s) is held for `dt` seconds,
/// `f_m_c' = f_m_c · exp(v dt)` (seed 000, "Kinematic screw"), exact for a
/// constant screw. The rotation is re-orthonormalised against round-off.
///
/// Errors: [`Error::NonFinite`] when `v` or `dt` is not finite, or when the
/// product overflows (a huge `v dt`): the finiteness test comes before the
/// re-orthonormalisation, which would not terminate on a non-finite matrix.
pub fn integrate_camera(f_m_c: &Pose, v: &Screw, dt: f64) -> Result<Pose> {
    if !(dt.is_finite() && v.iter().all(|x| x.is_finite())) {
        return Err(Error::NonFinite { what: "camera screw or period" });
    }
    let mut next = *f_m_c * exp_map(v, dt);
    if !next.is_finite() {
        return Err(Error::NonFinite { what: "integrated camera pose" });
    }
    next.rotation.renormalize();
    Ok(next)
}

/// `exp(v dt)` for [`FreeCamera::apply`], without the product by the
/// identity and without [`integrate_camera`]'s iterative
/// re-orthonormalisation (more than half the cost of a step): the rotation
/// of [`exp_map`] is orthonormal to rounding, and the accumulated `c_m_o`
/// drifts by rounding either way (test
/// `apply_equals_integrate_camera_and_stays_orthonormal`).
fn step(v: &Screw, dt: f64) -> Result<Pose> {
    if !(dt.is_finite() && v.iter().all(|x| x.is_finite())) {
        return Err(Error::NonFinite { what: "camera screw or period" });
    }
    let next = exp_map(v, dt);
    if !next.is_finite() {
        return Err(Error::NonFinite { what: "integrated camera pose" });
    }
    Ok(next)
}

/// A camera that executes a velocity screw exactly: held constant for `dt`
/// seconds, the screw `v` (camera frame) moves the camera by
/// `c_m_c' = exp(v dt)` (see [`exp_map`]), so the object pose becomes
/// `c'_m_o = exp(v dt)⁻¹ · c_m_o`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeCamera {
    /// Pose of the object (or world) frame in the camera frame.
    pub c_m_o: Pose,
}

impl FreeCamera {
    /// A camera at `c_m_o`.
    pub fn new(c_m_o: Pose) -> Self {
        Self { c_m_o }
    }

    /// Applies the screw `v` (m/s, rad/s, camera frame) for `dt` seconds.
    ///
    /// Errors: [`Error::NonFinite`] for a non-finite screw or period (the
    /// pose is then unchanged).
    /// This is [`integrate_camera`] seen from the object,
    /// `c'_m_o = exp(v dt)⁻¹ · c_m_o`, to rounding: the step `exp(v dt)` is
    /// not re-orthonormalised (it is orthonormal to rounding already; 2000
    /// steps stay within 1e-12 of the re-orthonormalised integration).
    pub fn apply(&mut self, v: &Screw, dt: f64) -> Result<()> {
        let c_m_c_next = step(v, dt)?;
        self.c_m_o = c_m_c_next.inverse() * self.c_m_o;
        Ok(())
    }

    /// The camera pose in the object frame, `o_m_c = (c_m_o)⁻¹`.
    pub fn o_m_c(&self) -> Pose {
        self.c_m_o.inverse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn moving_forward_brings_the_object_closer() {
        let mut cam = FreeCamera::new(Pose::from_translation(Vector3::new(0.0, 0.0, 1.0)));
        cam.apply(&Screw::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0), 2.0).expect("finite");
        assert!((cam.c_m_o.translation.z - 0.8).abs() < 1e-15);
        assert!((cam.o_m_c().translation.z + 0.8).abs() < 1e-15);
        assert!(cam.apply(&Screw::repeat(f64::NAN), 1.0).is_err());
        assert!((cam.c_m_o.translation.z - 0.8).abs() < 1e-15);
    }

    /// 2000 steps of varied screws: `apply` follows the object pose given by
    /// `integrate_camera` (re-orthonormalised at each step) to 1e-12, and
    /// its rotation stays orthonormal to 1e-12.
    #[test]
    fn apply_equals_integrate_camera_and_stays_orthonormal() {
        let start = Pose::from_translation_tu_deg([0.1, -0.2, 1.0], [10.0, -20.0, 30.0]);
        let mut cam = FreeCamera::new(start);
        let mut reference = start;
        for i in 0..2000 {
            let t = i as f64 * 0.01;
            let v = Screw::new(0.1 * t.sin(), -0.05, 0.02 * t.cos(), 0.3 * (2.0 * t).sin(), -0.2, 0.1 * t.cos());
            cam.apply(&v, 0.04).expect("finite");
            reference = integrate_camera(&Pose::identity(), &v, 0.04).expect("finite").inverse() * reference;
        }
        let d = (cam.c_m_o.translation - reference.translation).norm();
        let r = cam.c_m_o.rotation.matrix();
        let dr = (r - reference.rotation.matrix()).norm();
        let ortho = (r.transpose() * r - nalgebra::Matrix3::identity()).norm();
        assert!(d < 1e-12 && dr < 1e-12 && ortho < 1e-12, "{d:e} m, {dr:e}, ‖RᵀR − I‖ = {ortho:e}");
    }

    /// A screw so large that `v dt` overflows gives an error at once (it
    /// used to spin forever in the re-orthonormalisation of a NaN matrix).
    #[test]
    fn an_overflowing_step_is_an_error_not_a_hang() {
        let v = Screw::new(1e300, 0.0, 0.0, 1e300, 1e300, 0.0);
        assert!(matches!(integrate_camera(&Pose::identity(), &v, 1e155), Err(Error::NonFinite { .. })));
        let small = integrate_camera(&Pose::identity(), &Screw::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0), 1.0);
        assert!((small.map(|p| p.translation.z).unwrap_or(f64::NAN) - 0.1).abs() < 1e-15);
    }
}
