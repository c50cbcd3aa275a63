"""Overhead of one servo iteration called from Python: features + law for
4 points (IBVS, L = current, pseudo-inverse), median over batches.

    python crates/vservo-py/bench/iteration.py

Prints the median time per call (µs) of:
* step_points: `Servo.step_points(xy, z, xy_star)` (one call: the 4 point
  features, the task and the law), arrays prepared beforehand;
* objects: 4 `Feature.point` + `Task.push` + `Servo.compute` (9 calls);
* loop: `project_points` + `step_points` + `integrate` (a full simulated
  iteration, as in examples/ibvs_4_points.py);
* getter: `servo.error_norm`, the cost of one trivial call into the
  extension (the floor of any call).
"""
import statistics
import time

import numpy as np

import vservo as vs

P = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
c_m_o = vs.Pose([0.15, -0.1, 1.0], np.radians([10, -10, 50]))
xy, z = vs.project_points(c_m_o, P)
xs, zs = vs.project_points(vs.Pose([0, 0, 0.75]), P)
servo = vs.Servo(gain=0.5)
task = vs.Task()
desired = [xs[i].copy() for i in range(4)]


def step_points():
    servo.step_points(xy, z, xs)


def objects():
    task.clear()
    for i in range(4):
        task.push(vs.Feature.point(xy[i, 0], xy[i, 1], z[i]), desired[i])
    servo.compute(task)


def loop():
    a, b = vs.project_points(c_m_o, P)
    v = servo.step_points(a, b, xs)
    vs.integrate(c_m_o, v, 0.04)


def getter():
    servo.error_norm


def median_us(f, calls=2000, batches=51):
    for _ in range(calls):
        f()
    per = []
    for _ in range(batches):
        t0 = time.perf_counter_ns()
        for _ in range(calls):
            f()
        per.append((time.perf_counter_ns() - t0) / calls / 1000)
    return statistics.median(per)


if __name__ == "__main__":
    for name, f in [("step_points", step_points), ("objects", objects), ("loop", loop), ("getter", getter)]:
        print(f"{name:12s} {median_us(f):7.2f} µs per call (median of 51 batches of 2000)")
