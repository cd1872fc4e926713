"""The Python module against the command line: the same code behind both, so
the same inputs give the same numbers (to the bit where the code path is the
same: model inspection, identification, the navigation run)."""
import csv
import json
import os
import subprocess

import numpy as np
import pytest

import mobman

CLI = os.environ["MOBMAN_CLI"]  # the build's mobman program (set by ctest)


def run_cli(*args, cwd=None):
    r = subprocess.run([CLI, *args], capture_output=True, text=True, cwd=cwd)
    return r.returncode, r.stdout, r.stderr


def inspect_cli(*args):
    rc, out, err = run_cli("model", "inspect", "--json", *args)
    assert rc == 0, err
    return json.loads(out)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


# model_inspect returns exactly the keys and values of `mobman model inspect --json`.
@pytest.mark.parametrize("kwargs,args", [
    (dict(q=[0, 0, 0, 0, 0.3, 0.4, 0.6, 0]), ["--q", "0,0,0,0,0.3,0.4,0.6,0"]),
    (dict(q=[1, 2, 0.5, 0.1, 0.3, 0.4, 0.6, 0.2], qdot=[0.2, 0.1, 0.5, -0.3, 0.2, 0.1, 0.4],
          payload=1.2),
     ["--q", "1,2,0.5,0.1,0.3,0.4,0.6,0.2", "--qdot", "0.2,0.1,0.5,-0.3,0.2,0.1,0.4",
      "--payload", "1.2"]),
    (dict(q=[0.1, 0.2, 0.3, 0.4, 0.5], fixed_base=True),
     ["--q", "0.1,0.2,0.3,0.4,0.5", "--fixed-base"]),
])
def test_model_inspect_is_the_cli(kwargs, args):
    assert mobman.model_inspect(**kwargs) == inspect_cli(*args)


def test_model_inspect_of_another_robot_is_the_cli():
    data = os.path.join(os.environ["MOBMAN_SOURCE_DIR"], "tests/data")
    urdf, act = os.path.join(data, "panda_arm.urdf"), os.path.join(data, "panda_actuation.yaml")
    q = [0.1, -0.2, 0.3, -1.5, 0.2, 1.2, 0.4]
    assert mobman.model_inspect(q, robot=urdf, actuation=act, fixed_base=True) == inspect_cli(
        "--robot", urdf, "--actuation", act, "--fixed-base", "--q", ",".join(map(str, q)))


# A bad vector is refused with the command line's message (exit 2 there).
def test_bad_input_has_the_cli_message():
    with pytest.raises(mobman.InputError) as e:
        mobman.model_inspect([0, 0, 0])
    rc, _, err = run_cli("model", "inspect", "--json", "--q", "0,0,0")
    assert rc == 2
    assert str(e.value) in err
    assert "expected 8 values (x, y, theta, waist" in str(e.value)
    assert issubclass(mobman.InputError, ValueError)
    with pytest.raises(mobman.InputError, match="no such file|cannot|not found|does not exist"):
        mobman.load_robot("/nonexistent/robot.urdf")


# The plant's queries are the ones model_inspect reports, as numpy arrays.
def test_plant_queries_are_model_inspect():
    q = [0.5, -0.2, 0.3, 0.1, 0.3, 0.4, 0.6, 0.2]
    qdot = [0.2, 0.1, 0.5, -0.3, 0.2, 0.1, 0.4]
    plant = mobman.Plant(mobman.load_robot())
    s = plant.default_state()
    plant.set_configuration(s, q)
    plant.set_speeds(s, qdot)
    ref = mobman.model_inspect(q, qdot)
    assert plant.speed_names == ref["joints"]
    assert plant.coordinate_names == ref["coordinates"]
    np.testing.assert_array_equal(plant.mass_matrix(s), np.array(ref["mass_matrix"]))
    np.testing.assert_array_equal(plant.bias_forces(s), ref["bias"])
    np.testing.assert_array_equal(plant.gravity_forces(s), ref["gravity"])
    z = plant.zmp(s, np.zeros(len(qdot)))
    np.testing.assert_array_equal(z["zmp"], ref["zmp"])
    assert z["stability_margin"] == ref["stability_margin"]
    np.testing.assert_array_equal(plant.configuration(s), q)
    # speeds() reads back what set_speeds wrote; rounding of u = S(q) nu and back
    np.testing.assert_allclose(plant.speeds(s), qdot, rtol=0, atol=1e-12)
    with pytest.raises(mobman.InputError, match="expected 7 values"):
        plant.set_speeds(s, [0.0])


# The actuation file's rotor model reaches the plant from Python: with the
# armature the mass matrix carries N^2 J_m on the joints' diagonal (the
# shoulder's N = 160, J_m = 2e-5: 0.512 kg m^2), and the default is the gyrostat.
def test_rotor_model_is_the_actuation_files(tmp_path):
    robot = mobman.load_robot()
    assert robot.rotor_model == "gyrostat"
    text = open(robot.actuation_path).read().replace("rotor_model: gyrostat", "rotor_model: armature")
    act = tmp_path / "armature.yaml"
    act.write_text(text)
    armature = mobman.load_robot(robot.urdf_path, str(act))
    assert armature.rotor_model == "armature"
    q = [0.0, 0.0, 0.0, 0.1, 0.3, 0.4, 0.6, 0.2]
    m = []
    for r in (robot, armature):
        plant = mobman.Plant(r)
        s = plant.default_state()
        plant.set_configuration(s, q)
        m.append(plant.mass_matrix(s))
    # Both carry the reflected inertia; they differ by the rotors' own
    # inertia about the other axes (J_m-sized, far below 1e-3 kg m^2).
    assert abs(m[1][3, 3] - m[0][3, 3]) < 1e-3
    assert m[1][3, 3] > 0.512


# plant-demo's voltage step with the same integrator, tolerance and report
# times as the program: the same trajectory.
def test_voltage_step_is_plant_demo(tmp_path):
    rc, _, err = run_cli("plant-demo", "--fall-duration", "0.01", "--step-duration", "0.05",
                         "--no-plots", "--out", str(tmp_path / "demo"))
    assert rc == 0, err
    columns, rows = read_csv(tmp_path / "demo" / "step.csv")
    plant = mobman.Plant(mobman.load_robot())
    s = plant.default_state()
    plant.set_configuration(s, [0, 0, 0, 0, 0.2, 1.4, 0.8, 0])
    plant.set_voltages(s, [3, 3, 3, 3, 3, 6, 6])
    integ = mobman.Integrator(plant, method="cpodes", rtol=1e-6)
    integ.initialize(s)
    # The program's report times, k * dt with dt = 0.1 ms (not the CSV's
    # rounded ones): each stepTo stops CPodes at the same instants.
    for k in range(1, len(rows)):
        s = integ.step_to(k * 1e-4)
    last = dict(zip(columns, rows[-1]))
    names = (["x", "y", "theta"] + ["q_" + n for n in plant.arm_joint_names] + ["v", "omega"]
             + ["dq_" + n for n in plant.arm_joint_names] + ["i_" + n for n in plant.motor_names])
    got = np.concatenate([plant.configuration(s), plant.speeds(s), plant.currents(s)])
    want = np.array([last[n] for n in names])
    # The same plant, method (CPodes' BDF), accuracy 1e-6 and report times;
    # plant-demo drives Simbody's CPodesIntegrator with its defaults, the
    # module mobman's wrapper (constraint tolerance, projection), so they
    # agree within what each run's error at 1e-6 allows: measured 4e-6
    # relative at most; 1e-4 relative plus 1e-6 absolute is far from the
    # step's own changes (the currents rise to amperes in this time).
    np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-6)
    assert integ.statistics()["steps"] > 0
    # and CVODE, the project's stiff integrator, agrees within its tolerance
    cv = mobman.Integrator(plant, method="cvode", rtol=1e-6)
    s0 = plant.default_state()
    plant.set_configuration(s0, [0, 0, 0, 0, 0.2, 1.4, 0.8, 0])
    plant.set_voltages(s0, [3, 3, 3, 3, 3, 6, 6])
    cv.initialize(s0)
    s1 = cv.step_to(last["t"])
    # 1e-4 m/s and 1e-3 A: a few times rtol 1e-6 times the step's scales
    # (speeds 0.2 m/s, currents up to 2 A) accumulated over 500 steps
    np.testing.assert_allclose(plant.speeds(s1)[:2], plant.speeds(s)[:2], atol=1e-4)
    np.testing.assert_allclose(plant.currents(s1), plant.currents(s), atol=1e-3)


# identify: a log in, a model out, the same file as `mobman identify` writes.
def test_identify_writes_the_cli_model(tmp_path):
    rc, _, err = run_cli("excite", "--duration", "4", "--out", str(tmp_path / "exc"))
    assert rc == 0, err
    log = str(tmp_path / "exc" / "log.csv")
    rc, _, err = run_cli("identify", "--log", log, "--out", str(tmp_path / "cli.yaml"))
    assert rc == 0, err
    r = mobman.identify(log, str(tmp_path / "py.yaml"))
    cli = (tmp_path / "cli.yaml").read_text()
    py = (tmp_path / "py.yaml").read_text()
    assert py == cli
    assert len(r["theta"]) == len(r["parameters"]) > 0
    assert r["model"] == str(tmp_path / "py.yaml")


# Roadmap queries in the shipped scenario's known map.
def test_roadmap_query():
    rm = mobman.Roadmap()
    assert rm.nodes > 100 and rm.edges > rm.nodes
    start = rm.label_pose(rm.labels[0])
    goal = rm.label_pose(rm.labels[-1])
    q = rm.query([start["x"], start["y"], start["theta"]], [goal["x"], goal["y"], goal["theta"]])
    assert q["status"] == "solved", q["message"]
    w = q["waypoints"]
    assert (w[0]["x"], w[0]["y"]) == pytest.approx((start["x"], start["y"]))
    assert (w[-1]["x"], w[-1]["y"]) == pytest.approx((goal["x"], goal["y"]))
    # The Reeds-Shepp length is at least the straight-line distance.
    assert q["length"] >= np.hypot(goal["x"] - start["x"], goal["y"] - start["y"])
    bad = rm.query([-100, -100, 0], [goal["x"], goal["y"], goal["theta"]])
    assert bad["status"] == "start invalid"
    with pytest.raises(mobman.InputError, match="expected 3 values"):
        rm.query([0, 0], [1, 1, 0])


# The navigation study without files is `mobman navigate`'s run, to the bit.
def test_run_navigation_is_the_cli(tmp_path):
    r = mobman.run_navigation(t_max=4.0)
    rc, _, err = run_cli("navigate", "--t-max", "4", "--no-plots", "--quiet",
                         "--out", str(tmp_path / "nav"))
    assert rc in (0, 1), err  # 1: the goal is not reached in 4 s
    columns, rows = read_csv(tmp_path / "nav" / "trajectory.csv")
    assert r["columns"] == columns
    np.testing.assert_array_equal(r["trajectory"], rows)
    summary = json.loads((tmp_path / "nav" / "summary.json").read_text())
    # One RunNavigate under both: the summary is summary.json's but the
    # figures' status, every number to the last digit (the JSON is written
    # with round-trip precision).
    assert summary.pop("plots") == "skipped (--no-plots)"
    assert r["summary"] == summary
    assert "negative_controls" not in r["summary"] and r["warnings"] == []
    assert r["trajectory"][-1, 0] == pytest.approx(4.0)


# The arm controllers in closed loop on the fixed-base plant, the move of
# `mobman uub`'s reference from a resting start.
START = [0.0, 0.3, 0.6, 0.2, 0.0]
GOAL = [0.8, 0.5, 0.6, -0.5, 0.8]


def closed_loop(law, plant_payload=None, duration=6.0, **kwargs):
    robot = mobman.load_robot()
    plant = mobman.Plant(robot, fixed_base=True, payload=plant_payload)
    s = plant.default_state()
    plant.set_configuration(s, START)
    arm = mobman.ArmController(robot, law=law, start=START, goal=GOAL, move_time=2.0, **kwargs)
    out = mobman.run_closed_loop(plant, arm, s, duration)
    assert out["ok"], out["message"]
    return out


def test_computed_torque_with_the_true_model_tracks_to_the_solver_tolerance():
    out = closed_loop("computed_torque", duration=4.0)
    assert out["q"].shape == (401, 5) and out["t"][-1] == pytest.approx(4.0)
    # nominal model = plant (no payload): the error is the integration's,
    # rtol 1e-4 on a 1 rad move gives at most ~1e-4 rad
    assert np.abs(out["error"]).max() < 1e-4
    np.testing.assert_allclose(out["q"][-1], GOAL, atol=1e-6)


def test_the_menn_learns_an_unknown_payload_that_computed_torque_cannot():
    # 1.2 kg at the hand (Table 1's maximum) that the nominal model lacks.
    menn = closed_loop("menn", plant_payload=1.2)
    ct = closed_loop("computed_torque", plant_payload=1.2)
    t = menn["t"]
    rms = lambda o: np.sqrt((o["error"][t >= 3.0] ** 2).sum(axis=1).mean())
    # measured: MENN 7.7e-4 rad, computed torque 0.19 rad (its K_D a must
    # carry the payload's gravity); the bounds sit a decade from each
    assert rms(menn) < 0.01
    assert rms(ct) > 0.05
    assert menn["weight_norm"][-1] > 0.5  # the weights did move
    assert np.all(ct["weight_norm"] == 0.0)  # a baseline has no MENN


def test_bad_controller_options_name_the_field():
    robot = mobman.load_robot()
    with pytest.raises(mobman.InputError, match="arm.kd"):
        mobman.ArmController(robot, start=START, goal=GOAL, kd=-1.0)
    with pytest.raises(mobman.InputError, match="menn"):
        mobman.ArmController(robot, law="fuzzy", start=START, goal=GOAL)
    plant = mobman.Plant(robot)  # mobile
    arm = mobman.ArmController(robot, start=START, goal=GOAL)
    with pytest.raises(mobman.InputError, match="fixed base"):
        mobman.run_closed_loop(plant, arm, plant.default_state(), 1.0)


# The excitation experiment: the log `mobman excite` writes, to the bit, and
# the chain log in, model out in Python.
def test_run_excitation_is_the_cli_and_feeds_identify(tmp_path):
    rc, _, err = run_cli("excite", "--duration", "4", "--out", str(tmp_path / "exc"))
    assert rc == 0, err
    log = tmp_path / "py_log.csv"
    r = mobman.run_excitation(duration=4.0, log_path=str(log))
    assert r["ok"], r["message"]
    assert log.read_text() == (tmp_path / "exc" / "log.csv").read_text()
    columns, rows = read_csv(log)
    np.testing.assert_array_equal(r["t"], rows[:, 0])
    np.testing.assert_array_equal(r["q"][:, 0], rows[:, columns.index("q_" + r["joints"][0])])
    fit = mobman.identify(str(log), str(tmp_path / "model.yaml"))
    assert (tmp_path / "model.yaml").exists() and np.all(np.isfinite(fit["theta"]))
    with pytest.raises(mobman.InputError, match="duration"):
        mobman.run_excitation(duration=0.5)  # not longer than the 3 s fade-in


# The program's error taxonomy as Python exceptions: bad input (exit 2), a
# result that cannot be written (exit 4), a numerical failure (exit 1).
def test_errors_follow_the_programs_taxonomy(tmp_path):
    assert issubclass(mobman.InputError, ValueError)
    assert issubclass(mobman.OutputError, OSError)
    assert issubclass(mobman.NumericalError, ArithmeticError)
    r = mobman.run_excitation(duration=4.0, log_path=str(tmp_path / "log.csv"))
    assert r["ok"]
    missing = str(tmp_path / "no" / "such" / "dir" / "model.yaml")
    with pytest.raises(mobman.OutputError):
        mobman.identify(str(tmp_path / "log.csv"), missing)
    rc, _, _ = run_cli("identify", "--log", str(tmp_path / "log.csv"), "--out", missing)
    assert rc == 4
    # A step the integrator cannot take: an explicit method with far too
    # large a fixed step on the stiff currents (L/r ~ 0.2 ms) blows up.
    plant = mobman.Plant(mobman.load_robot())
    integ = mobman.Integrator(plant, method="euler", step=0.05)
    s = plant.default_state()
    plant.set_voltages(s, [24.0] * 7)
    integ.initialize(s)
    with pytest.raises(mobman.NumericalError):
        for k in range(1, 200):
            integ.step_to(0.05 * k)


SHORT_UUB = """trials: 2
duration: 1.5
transient: 1.0
series_trials: 1
baselines: [pd_gravity]
reference:
  move_time: 1.0
bounds:
  pilot_trials: 1
kd_sweep:
  values: [5.0, 20.0]
  trials: 1
subsystems: [arm_fixed_base]
negative_controls:
  names: [kd_hundredth]
  trials: 1
"""


def csv_table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


# run_uub is `mobman uub` without files: the same summary (but the figures'
# status), bounds and tables, to the last digit the CSV holds (17
# significant digits: a double's exact round trip).
def test_run_uub_is_the_cli(tmp_path):
    config = tmp_path / "uub.yaml"
    config.write_text(SHORT_UUB)
    rc, _, err = run_cli("uub", "--quiet", "--no-plots", "--config", str(config),
                         "--out", str(tmp_path / "run"))
    assert rc in (0, 1), err
    r = mobman.run_uub(str(config))
    assert r["failed"] == (rc == 1)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary.pop("plots") == "skipped (--no-plots)"
    assert r["summary"] == summary
    assert r["verdict"] == summary["theorem"]["verdict"] == "not_applicable"
    assert r["bounds"] == json.loads((tmp_path / "run" / "bounds.json").read_text())
    for name in ("trials", "negative_controls", "series", "kd_sweep"):
        assert_table_is_csv(r[name], tmp_path / "run" / (name + ".csv"))
    # The negative control (K_D / 100) is found violated, in Python as in the program.
    assert r["summary"]["negative_controls_detected"] == 1
    assert r["negative_controls"]["negative_control"] == ["kd_hundredth"]
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant:\n  mismatch: 1.5\n")
    with pytest.raises(mobman.InputError, match="plant.mismatch"):
        mobman.run_uub(str(bad))


SHORT_ACCURACY = """duration: 0.1
sample_interval: 0.05
reference:
  rtol: 1.0e-8
sweep:
  adaptive: [cvode, rk-merson]
  tolerances: [1.0e-4, 1.0e-6]
  fixed: [rk4]
  steps: [2.0e-4]
inductance_sweep:
  values: [2.0e-2]
  duration: 0.01
  integrators: [cvode]
scenarios:
  duration: 0.1
  adaptive: [cvode]
"""


def assert_table_is_csv(table, path):
    columns, rows = csv_table(path)
    assert table["columns"] == columns, path
    assert len(rows) > 0, path
    for k, column in enumerate(columns):
        cells = [row[k] for row in rows]
        if isinstance(table[column], list):
            assert table[column] == cells, (path, column)
        else:
            np.testing.assert_array_equal(table[column], np.array(cells, dtype=float),
                                          err_msg=str(path) + " " + column)


# run_accuracy is `mobman accuracy` without files: the same summary (but the
# figures' status) and tables, with the study's verdict on RK-Merson / CVODE.
def test_run_accuracy_is_the_cli(tmp_path):
    config = tmp_path / "accuracy.yaml"
    config.write_text(SHORT_ACCURACY)
    rc, _, err = run_cli("accuracy", "--quiet", "--no-plots", "--config", str(config),
                         "--out", str(tmp_path / "run"))
    assert rc == 0, err
    r = mobman.run_accuracy(str(config))
    assert r["complete"]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary.pop("plots") == "skipped (--no-plots)"
    assert r["summary"] == summary
    for name in ("work_precision", "inductance_sweep", "scenarios", "events"):
        assert_table_is_csv(r[name], tmp_path / "run" / (name + ".csv"))
    # --scenario-seed as scenario_seed: the drawn scenario in the resolved
    # config (a study of one CVODE run).
    one = tmp_path / "one.yaml"
    one.write_text("duration: 0.1\nsweep:\n  adaptive: [cvode]\n  tolerances: [1.0e-4]\n"
                   "  fixed: []\ninductance_sweep:\n  values: []\nrotor_models:\n  compare: []\n"
                   "  integrators: []\nscenarios:\n  names: []\n")
    rc, _, err = run_cli("accuracy", "--quiet", "--no-plots", "--config", str(one),
                         "--scenario-seed", "7", "--out", str(tmp_path / "seeded"))
    assert rc == 0, err
    seeded = mobman.run_accuracy(str(one), scenario_seed=7)
    on_disk = json.loads((tmp_path / "seeded" / "config.json").read_text())
    assert seeded["config"]["scenario"] == on_disk["scenario"]
    assert seeded["config"]["scenario"] != r["config"]["scenario"]
    # The reference (CVODE at 1e-8) agrees with CPodes to about its tolerance.
    assert r["summary"]["reference"]["agreement_relative"] < 1e-6
    with pytest.raises(mobman.InputError, match="sweep.steps"):
        bad = tmp_path / "bad.yaml"
        bad.write_text("duration: 0.1\nsweep:\n  steps: [0.5]\n")
        mobman.run_accuracy(str(bad))


def run_platform(scale, feedforward):
    robot = mobman.load_robot()
    plant = mobman.Plant(robot)
    s = plant.default_state()
    q = np.zeros(len(plant.coordinate_names))
    q[-5:] = [0.0, 0.2, 1.2, 0.0, 0.0]  # the travel pose
    plant.set_configuration(s, q)
    arm = mobman.ArmController(robot, "menn", start=q[-5:], goal=q[-5:], on_platform=True)
    platform = mobman.PlatformController(robot, times=[0, 2], v=[0.3, 0.4], omega=[0, 0.3], q=q,
                                         k_v=1500 * scale, k_omega=150 * scale,
                                         nominal_feedforward=feedforward)
    r = mobman.run_closed_loop(plant, arm, s, 4.0, platform=platform)
    assert r["ok"], r["message"]
    late = r["t"] >= 3.0  # after the reference's last ramp (2-3 s)
    return np.linalg.norm(r["v_d"] - r["v"], axis=1)[late].max(), np.abs(r["error"]).max()


# The platform controller on its own (Section 4.2) drives the whole robot
# with the arm held by its MENN: the speed error after the last ramp stays
# below 5 mm/s (measured 1.5e-3), the arm within 0.02 rad (5.7e-3). The
# negative control, the gains of eq. (49) a hundred times smaller and no
# nominal feedforward, fails that check (8.1e-2, sixteen times the bound).
def test_the_platform_controller_tracks_its_reference_and_its_negative_control_does_not():
    speed_error, arm_error = run_platform(1.0, True)
    assert speed_error < 5e-3
    assert arm_error < 0.02
    broken, _ = run_platform(0.01, False)
    assert broken > 5e-3 * 5
    with pytest.raises(mobman.InputError, match="mobile plant"):
        robot = mobman.load_robot()
        plant = mobman.Plant(robot, fixed_base=True)
        arm = mobman.ArmController(robot, "menn", start=np.zeros(5), goal=np.zeros(5))
        pc = mobman.PlatformController(robot, times=[0], v=[0.1], omega=[0.0])
        mobman.run_closed_loop(plant, arm, plant.default_state(), 1.0, platform=pc)


# run_plan is `mobman plan` without files: the same summary (but the
# figure's status) and tables, the kinematic run's included.
def test_run_plan_is_the_cli(tmp_path):
    # 300 nodes (as tests/studies/plan_test.cc): the route is solved and driven in 0.5 s.
    r = mobman.run_plan(simulate=True, nodes=300)
    rc, _, err = run_cli("plan", "--simulate", "--nodes", "300", "--no-plots", "--out",
                         str(tmp_path / "plan"))
    assert rc == 0, err
    summary = json.loads((tmp_path / "plan" / "summary.json").read_text())
    assert summary.pop("plots") == "skipped (--no-plots)"
    assert r["summary"] == summary
    assert r["summary"]["simulation"]["reached_goal"]
    for name in ("nodes", "path", "trajectory"):
        assert_table_is_csv(r[name], tmp_path / "plan" / (name + ".csv"))
    columns, rows = csv_table(tmp_path / "plan" / "events.csv")
    kind = columns.index("kind")
    assert [e["kind"] for e in r["events"]] == [row[kind] for row in rows]
    assert "trajectory" not in mobman.run_plan(nodes=200)  # no run without simulate
    with pytest.raises(mobman.InputError, match="planner"):
        mobman.run_plan(planner="teleport")


# run_plant_demo is `mobman plant-demo` without files.
def test_run_plant_demo_is_the_cli(tmp_path):
    r = mobman.run_plant_demo(fall_duration=0.05, step_duration=0.02)
    rc, _, err = run_cli("plant-demo", "--fall-duration", "0.05", "--step-duration", "0.02",
                         "--no-plots", "--out", str(tmp_path / "demo"))
    assert rc == 0, err
    summary = json.loads((tmp_path / "demo" / "summary.json").read_text())
    assert summary.pop("plot") == "skipped (--no-plots)"
    assert r["summary"] == summary
    assert_table_is_csv(r["fall"], tmp_path / "demo" / "fall.csv")
    assert_table_is_csv(r["step"], tmp_path / "demo" / "step.csv")
    with pytest.raises(mobman.InputError, match="--fall-duration = inf"):
        mobman.run_plant_demo(fall_duration=float("inf"))


# A velocity reference the controller cannot follow is refused with the
# argument named, as uub's configuration is (one VelocityReference::Validate).
@pytest.mark.parametrize("times,v,omega,ramp_time,match", [
    ([0.5, 1.0], [0.1, 0.2], [0.0, 0.0], 1.0, "times must start at 0"),
    ([0.0, 2.0, 1.0], [0.1, 0.2, 0.1], [0.0] * 3, 1.0, "times must increase"),
    ([0.0], [float("nan")], [0.0], 1.0, "segment 0 has a non-finite"),
    ([0.0], [0.1], [50.0], 1.0, "segment 0 has a non-finite or implausible speed"),
    ([0.0], [0.1], [0.0], 0.0, "ramp_time = 0, must be > 0"),
])
def test_a_bad_velocity_reference_is_refused(times, v, omega, ramp_time, match):
    robot = mobman.load_robot()
    with pytest.raises(mobman.InputError, match="PlatformController: " + match):
        mobman.PlatformController(robot, times=times, v=v, omega=omega, ramp_time=ramp_time)


SHORT_IDLOOP = """excite:
  excitation: {base_frequency: 0.25, evaluations: 100}
  run: {duration: 8.0, ramp_time: 1.0, rate: 500}
tracking: {trials: 1, duration: 3.0, laws: [computed_torque]}
"""


# run_idloop is `mobman idloop` without files: the same log, truth, summary
# and trials, and the same identified model but for the name of its log.
def test_run_idloop_is_the_cli(tmp_path):
    config = tmp_path / "idloop.yaml"
    config.write_text(SHORT_IDLOOP)
    run = tmp_path / "run"
    rc, _, err = run_cli("idloop", "--quiet", "--config", str(config), "--out", str(run))
    assert rc == 0, err
    r = mobman.run_idloop(str(config))
    assert r["summary"] == json.loads((run / "summary.json").read_text())
    assert r["log"] == (run / "excitation_log.csv").read_text()
    assert r["truth_model"] == (run / "truth.yaml").read_text()
    assert r["identified_model"] == (run / "identified_model.yaml").read_text().replace(
        str(run) + "/", "")
    assert_table_is_csv(r["trials"], run / "trials.csv")
    # The identified model tracks like the truth (the CLI's test asks the same).
    j = r["summary"]["tracking"]["computed_torque"]
    assert j["identified_error_rms"] < 0.1 * j["prior_error_rms"]
