//! A simulation step performs no heap allocation: every robot is stepped
//! with every command frame it accepts (including the pseudo-inverse of
//! screw commands), its camera Jacobian is written into a pre-built buffer
//! and its pose read, under a counting global allocator.

use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use vservo_core::{Pose, Screw};
use vservo_sim::robot::{Command, CommandFrame, EyeToHand, FreeCamera, PanTilt, Robot, SerialArm, Unicycle};
use vservo_sim::target::{Motion, SinusoidKind, Target};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    // Per thread, so that tests running in parallel do not count each
    // other's allocations.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

#[allow(unsafe_code)]
// SAFETY: forwards every call unchanged to the system allocator; the only
// extra work is a thread-local flag read and an atomic increment.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` and returns how many allocations it made on this thread.
fn count<F: FnMut()>(mut f: F) -> usize {
    ALLOCATIONS.with(|a| a.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|a| a.get())
}

fn exercise(robot: &mut dyn Robot) -> usize {
    let n = robot.dof();
    let mut jac = DMatrix::zeros(6, n);
    let qd = [0.01; 8];
    let v = Screw::new(0.001, -0.002, 0.003, 0.002, 0.001, -0.001);
    let commands =
        [Command::Joints(&qd[..n]), Command::CameraScrew(v), Command::EndEffectorScrew(v), Command::FixedFrameScrew(v)];
    count(|| {
        for _ in 0..20 {
            for cmd in &commands {
                if robot.accepts(cmd.frame()) {
                    let rep = robot.step(cmd, 0.01).expect("valid step");
                    assert!(rep.saturation > 0.0);
                } else {
                    // Rejections are typed errors and allocate nothing either.
                    assert!(robot.step(cmd, 0.01).is_err());
                }
            }
            robot.camera_jacobian(&mut jac).expect("shape");
            let _ = robot.f_m_c();
            let _ = robot.singularity();
            let _ = robot.carried_object();
        }
    })
}

#[test]
fn stepping_does_not_allocate() {
    // The counter sees allocations.
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    let mut free = FreeCamera::new(Pose::identity()).expect("pose").with_velocity_limits(0.5, 1.0).expect("limits");
    let mut pan_tilt = PanTilt::new();
    let mut puma = SerialArm::puma560();
    let mut qn = SerialArm::PUMA560_QN;
    qn[2] = -core::f64::consts::PI;
    puma.set_joint_positions(&qn).expect("limits");
    let mut ur = SerialArm::ur5e();
    ur.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4]).expect("limits");
    let mut e2h = EyeToHand::new(ur.clone(), Pose::identity(), Pose::identity()).expect("poses");
    let mut uni = Unicycle::new();
    let robots: [&mut dyn Robot; 6] = [&mut free, &mut pan_tilt, &mut puma, &mut ur, &mut e2h, &mut uni];
    for robot in robots {
        let name = robot.name().to_string();
        let allocations = exercise(robot);
        assert_eq!(allocations, 0, "{name} allocated {allocations} times");
    }
    // Unsupported frames really were exercised.
    assert!(!PanTilt::new().accepts(CommandFrame::Fixed));

    let target = Target::new(
        Pose::identity(),
        Motion::Sinusoidal {
            kind: SinusoidKind::Rotation,
            axis: nalgebra::Vector3::z(),
            amplitude: 0.2,
            frequency: 0.5,
            phase: 0.0,
        },
    )
    .expect("target");
    let allocations = count(|| {
        for i in 0..100 {
            let t = i as f64 * 0.01;
            let _ = target.pose_at(t).expect("t");
            let _ = target.velocity_at(t).expect("t");
        }
    });
    assert_eq!(allocations, 0);
}

/// A whole run allocates the same with 40 iterations as with 80: nothing
/// per iteration, for the exact path and the camera in the loop (render,
/// track, features, law, step), and with a zoom, without recording.
#[test]
fn runs_allocate_nothing_per_iteration() {
    use vservo_sim::runner::{RunOptions, Simulation};
    use vservo_sim::scenario::{Scenario, builtin};
    for name in [
        "ibvs-4-points",
        "ibvs-4-points-images",
        "moments-images",
        "stereo-points",
        "point-line-distance",
        "line-angle",
        "zoom-pixel-point",
    ] {
        let b = builtin::get(name).expect("built in");
        let mut s = Scenario::from_toml(b.text, b.name).expect("valid");
        s.stop_error = 0.0;
        let mut allocations = |n: usize| {
            s.max_iterations = n;
            let mut sim = Simulation::new(&s).expect("builds");
            count(|| {
                let r = sim.run(RunOptions::default()).expect("runs");
                assert_eq!(r.iterations, n);
            })
        };
        let (short, long) = (allocations(40), allocations(80));
        println!("{name}: {short} allocations in a 40-iteration run, {long} in an 80-iteration one");
        assert_eq!(short, long, "{name} allocates per iteration");
    }
}
