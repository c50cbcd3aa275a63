"""IBVS on 4 points from Python: the seed's classic experiment in 9 lines."""
import numpy as np, vservo as vs
P = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])  # object points (m)
c_m_o, servo = vs.Pose([0.15, -0.1, 1.0], np.radians([10, -10, 50])), vs.Servo(gain=0.5)
xy_star, _ = vs.project_points(vs.Pose([0, 0, 0.75]), P)  # desired image points
for k in range(1000):
    v = servo.step_points(*vs.project_points(c_m_o, P), xy_star)  # features + law -> (v, w)
    c_m_o = vs.integrate(c_m_o, v, 0.04)  # the free camera moves for dt = 0.04 s
    if servo.error_norm < 1e-6: break
print(f"converged in {k + 1} iterations, |e| = {servo.error_norm:.1e}, c_m_o = {c_m_o}")
