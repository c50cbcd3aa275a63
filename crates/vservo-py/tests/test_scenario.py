"""Scenarios: built-ins, files, dicts; runs against the Python loop on the
same law; trajectory shapes; sweep; errors located by key."""
import numpy as np
import pytest

import vservo as vs

SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])


def test_builtin_run_converges_with_trajectory():
    assert "ibvs-4-points" in vs.builtin_names()
    sc = vs.Scenario.builtin("ibvs-4-points")
    assert sc.name == "ibvs-4-points"
    r = sc.run()
    assert r.outcome == "converged" and r.converged
    assert r.final_error < 1e-6
    np.testing.assert_allclose(r.final_c_m_o.matrix(), sc.desired_pose.matrix(), atol=1e-5)
    tr = r.trajectory()
    n = r.iterations
    assert tr["iter"].shape == (n,) and tr["iter"].dtype == np.int64
    assert tr["commanded"].shape == (n, 6) and tr["applied"].shape == (n, 6)
    assert tr["c_m_o"].shape == (n, 4, 4)
    assert tr["s"].shape == (n, 8) and tr["e"].shape == (n, 8)
    assert tr["q"].shape == (n, 0)
    assert tr["e_norm"].dtype == np.float64 and np.all(np.diff(tr["e_norm"]) < 0)
    assert np.isnan(tr["stability_margin"]).all()
    assert r.trajectory_csv().startswith("iter,time,e_norm")
    assert sc.run(record=False).trajectory() is None


def test_runner_equals_the_python_loop_on_the_same_law():
    sc = vs.Scenario.builtin("ibvs-4-points")
    tr = sc.run().trajectory()
    servo = vs.Servo(gain=0.5)
    xs, _ = vs.project_points(sc.desired_pose, SQUARE)
    c_m_o = sc.initial_pose
    for k in range(5):
        np.testing.assert_allclose(c_m_o.matrix(), tr["c_m_o"][k], atol=1e-10)
        xy, z = vs.project_points(c_m_o, SQUARE)
        v = servo.step_points(xy, z, xs)
        np.testing.assert_allclose(v, tr["commanded"][k], atol=1e-10)
        np.testing.assert_allclose(xy.ravel(), tr["s"][k], atol=1e-10)
        c_m_o = vs.integrate(c_m_o, tr["applied"][k], 0.04)


def test_dict_and_toml_and_file_round_trip(tmp_path):
    sc = vs.Scenario.builtin("ibvs-4-points")
    d = sc.to_dict()
    assert d["control"]["gain"] == 0.5
    d["control"]["gain"] = 1.0
    d["initial"]["t"] = np.array([0.05, 0.0, 1.0])
    d["max_iterations"] = np.int64(800)  # numpy scalars keep their type
    fast = vs.Scenario.from_dict(d)
    slow = sc.run(record=False)
    quick = fast.run(record=False)
    assert quick.converged and quick.iterations < slow.iterations
    path = tmp_path / "s.toml"
    path.write_text(sc.to_toml())
    again = vs.Scenario.load(str(path)).run(record=False)
    assert again.iterations == slow.iterations
    assert vs.Scenario.from_toml(sc.to_toml()).run(record=False).iterations == slow.iterations


def test_sweep_and_initial_pose():
    sc = vs.Scenario.builtin("ibvs-4-points")
    poses = [vs.Pose([0.0, 0.0, 1.0], [0, 0, np.radians(a)]) for a in (10, 60, 179)]
    results = vs.sweep(sc, poses)
    assert len(results) == 3
    summary = vs.sweep_arrays(results)
    assert summary["converged"].dtype == bool and summary["iterations"].dtype == np.int64
    assert summary["converged"][0] and summary["converged"][1]
    # the seed's 180° rotation about the optical axis with L = current: no convergence
    assert not summary["converged"][2]
    single = sc.run(record=False, initial_pose=poses[0])
    assert single.iterations == results[0].iterations


def test_dataframe_when_pandas_is_installed():
    pd = pytest.importorskip("pandas")
    df = vs.trajectory_frame(vs.Scenario.builtin("ibvs-4-points").run())
    assert isinstance(df, pd.DataFrame) and {"v0", "s7", "e_norm"} <= set(df.columns)


def test_scenario_errors(tmp_path):
    with pytest.raises(vs.ScenarioError):
        vs.Scenario.builtin("no-such-scenario")
    text = vs.Scenario.builtin("ibvs-4-points").to_toml().replace("gain = 0.5", "gain = -2.0")
    with pytest.raises(vs.ScenarioError, match="gain"):
        vs.Scenario.from_toml(text)
    with pytest.raises(ValueError):  # ScenarioError is a ValueError
        vs.Scenario.from_toml("not toml [[[")
    with pytest.raises(vs.ScenarioError, match="cannot read"):
        vs.Scenario.load(str(tmp_path / "missing.toml"))
    with pytest.raises(vs.ScenarioError):
        vs.Scenario.from_dict({"name": "x", "dt": "fast"})
    sc = vs.Scenario.builtin("ibvs-4-points")
    # a target behind the camera is a physical outcome, not an exception
    behind = sc.run(initial_pose=vs.Pose([0, 0, -1.0]))
    assert behind.outcome == "feature-left-image" and behind.iterations == 0 and not behind.converged
    assert "behind the camera" in behind.message


def test_every_sweep_run_has_its_own_noise():
    d = vs.Scenario.builtin("ibvs-4-points").to_dict()
    d["noise"] = {"seed": 3, "pixel_sigma": 0.5}
    sc = vs.Scenario.from_dict(d)
    p = vs.Pose([0.0, 0.0, 1.0], [0, 0, np.radians(10)])
    a, b, _ = vs.sweep(sc, [p, p, p])
    # the same start, two samples: two noise sequences
    assert a.final_error != b.final_error
    # run i has sample i's noise: a second sweep repeats it
    assert vs.sweep(sc, [p, p])[1].final_error == b.final_error
