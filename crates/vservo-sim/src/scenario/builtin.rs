//! Scenarios shipped inside the binary: the seeds' experiments, each with
//! a test asserting its documented outcome (`tests/builtin_scenarios.rs`).

/// A built-in scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Builtin {
    /// Its name (`vservo run NAME`).
    pub name: &'static str,
    /// One line: what it shows.
    pub summary: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

macro_rules! builtin {
    ($name:literal, $summary:literal) => {
        Builtin { name: $name, summary: $summary, text: include_str!(concat!("../../scenarios/", $name, ".toml")) }
    };
}

/// The default scenario (`vservo` with no arguments).
pub const DEFAULT: &str = "ibvs-4-points";

/// Every built-in scenario, the default first.
pub const ALL: &[Builtin] = &[
    builtin!("ibvs-4-points", "4-point IBVS, L = current, from a general pose (the README example)"),
    builtin!("ibvs-4-points-images", "The README example with the camera in the loop: rendered frames, 4 tracked dots"),
    builtin!("ibvs-4-points-desired", "The README example with L = L* (constant, desired)"),
    builtin!("ibvs-4-points-mean", "The README example with L = ½(L + L*)"),
    builtin!(
        "ibvs-4-points-saturated",
        "The README example with tight speed limits applied per component (saturation = scale-components)"
    ),
    builtin!("ibvs-broyden", "The README example with L̂ estimated on-line (Broyden), started from L at the start pose"),
    builtin!("ibvs-learned", "The README example with L̂ learned off-line from 12 exploratory motions at the goal"),
    builtin!(
        "secondary-large-projector",
        "4-point IBVS with a secondary motion: the large projector (Marey & Chaumette 2010) lets it act"
    ),
    builtin!(
        "free-camera-joint-limits",
        "One centred point: joint-limit avoidance keeps the free camera's x inside its bound"
    ),
    builtin!("rotation-180-current", "180° about the optical axis, L = current: the camera retreats along its axis"),
    builtin!(
        "rotation-180-desired",
        "180° about the optical axis, L = L*: the camera advances until the points leave the image"
    ),
    builtin!(
        "rotation-180-mean",
        "180° about the optical axis, L = ½(L + L*): singular (rank 4), a local minimum at once"
    ),
    builtin!("rotation-150-mean", "150° about the optical axis, L = ½(L + L*): converges by a near-pure rotation"),
    builtin!("ibvs-local-minimum", "4-point IBVS, L = current, 150° about the camera x axis: ends in a local minimum"),
    builtin!("pbvs-cdtc-tu", "PBVS s = (cd_t_c, θu): straight-line 3D camera path"),
    builtin!("pbvs-cto-tu", "PBVS s = (c_t_o, θu): straight-line path of the target origin in the camera frame"),
    builtin!("ibvs-2half-d", "2½D VS s = (x, y, log Z/Z*, θu): straight image trajectory of the chosen point"),
    builtin!("pbvs-estimated", "PBVS (cd_t_c, θu) with the pose estimated by VVS under 0.5 px noise: converges"),
    builtin!(
        "pbvs-estimated-coarse",
        "PBVS with the pose estimated through a coarse calibration: ends farther from the goal than IBVS"
    ),
    builtin!(
        "ibvs-2half-d-homography",
        "2½D VS with θu and Z/Z* from the homography of the planar target (no 3D model): converges"
    ),
    builtin!("lines", "IBVS with the (ρ, θ) of 4 straight lines"),
    builtin!(
        "vanishing-point",
        "Corridor following: a pan-tilt head servoes the vanishing point (x, y) of two floor edges"
    ),
    builtin!(
        "point-line-distance",
        "Brings an image point onto an image line: s = d, the point-to-line distance (1 dof)"
    ),
    builtin!("line-angle", "Servoes the angle between the images of two perpendicular edges (1 dof)"),
    builtin!(
        "stereo-points",
        "IBVS with a stereo pair: 4 points seen by two cameras, L stacked in the reference camera"
    ),
    builtin!(
        "zoom-pixel-point",
        "4 pixel points with the focal length as a 7th control variable: the zoom shares the approach with the camera"
    ),
    builtin!("ellipse-circle", "IBVS with the ellipse moments of a circle (5 dof)"),
    builtin!("sphere", "IBVS with the sphere feature (xg, yg, a) (3 dof)"),
    builtin!("segments", "IBVS with the (xc, yc, l, α) of 4 segments"),
    builtin!("moments", "IBVS with six image-moment features of a planar rectangle"),
    builtin!("moments-images", "The six-moment servo on rendered frames (grey-level region moments)"),
    builtin!("moments-vs-points", "The same rectangle with 4 image points: L far worse conditioned than with moments"),
    builtin!(
        "polar-signature",
        "IBVS on a non-convex heptagon: its centre of gravity and the Fourier coefficients of its polar signature"
    ),
    builtin!(
        "moments-c-invariants",
        "IBVS with six moment features whose (r1, r2) are the invariants (c6, c9) of a pentagon"
    ),
    builtin!(
        "pan-tilt-tracking-p",
        "Pan-tilt tracking of a target at constant speed, P control: constant tracking error"
    ),
    builtin!("pan-tilt-tracking-pi", "Pan-tilt tracking, PI control: the tracking error vanishes"),
    builtin!(
        "pan-tilt-tracking-pi-saturated",
        "Pan-tilt PI tracking from far off with 5 deg/s joint limits; anti-windup holds the integral while saturated"
    ),
    builtin!("pan-tilt-tracking-known", "Pan-tilt tracking with the known target motion as feed-forward"),
    builtin!(
        "pan-tilt-tracking-kalman",
        "Pan-tilt tracking with a Kalman estimate of the target motion as feed-forward"
    ),
    builtin!(
        "stack-tracking-kalman",
        "Priority stack on a moving target, a Kalman estimate per level: level 0 centres a point, level 1 the corners"
    ),
    builtin!("coarse-calibration", "4-point IBVS with intrinsics 15% / 30 px wrong: still converges in the image"),
    builtin!("arm-eye-in-hand", "UR5e, camera on the flange: 4-point IBVS in joint velocities"),
    builtin!("arm-eye-to-hand", "Fixed camera, target carried by a Puma 560: 4-point IBVS in joint velocities"),
    builtin!("arm-urdf", "UR5e from its URDF file (base_link → tool0): the arm-eye-in-hand run through the URDF chain"),
    builtin!("mobile-robot", "Unicycle with a pan camera: 4-point IBVS with (v, ω, pan rate)"),
    builtin!(
        "mobile-robot-no-pan",
        "Differential drive with a fixed camera (v, ω): centre a point and reach its depth, Euler integration"
    ),
];

/// The built-in scenario named `name`.
pub fn get(name: &str) -> Option<&'static Builtin> {
    ALL.iter().find(|b| b.name == name)
}

/// The names of all built-in scenarios.
pub fn names() -> impl Iterator<Item = &'static str> {
    ALL.iter().map(|b| b.name)
}

/// URDF files shipped with vservo, named in scenario files as
/// `model = { urdf = "builtin:NAME", ... }`: `(NAME, text)`.
///
/// * `ur5e`: the UR5e written from Universal Robots' published standard DH
///   parameters (the link frames are the DH frames; base `base_link`, tip
///   `tool0`), the same arm as `model = "ur5e"`.
pub const URDFS: [(&str, &str); 1] = [("ur5e", include_str!("../../urdf/ur5e.urdf"))];

/// The built-in URDF named `name`.
pub fn urdf(name: &str) -> Option<&'static str> {
    URDFS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}
