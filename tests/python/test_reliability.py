"""The Python module's share of docs/reliability.md: a mistake a caller can
make is an InputError or an OutputError naming it, never a crash of the
interpreter (SIGSEGV, SIGABRT), a raw RuntimeError or a silent default."""
import math
import os
import stat

import pytest

import mobman

START = [0.0, 0.3, 0.6, 0.2, 0.0]
GOAL = [0.8, 0.5, 0.6, -0.5, 0.8]


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("log") / "log.csv")
    assert mobman.run_excitation(duration=4.0, log_path=path)["ok"]
    return path


def test_identify_refuses_an_existing_output_unless_forced(log, tmp_path):
    out = tmp_path / "m.yaml"
    out.write_text("the user's own model\n")
    with pytest.raises(mobman.OutputError, match="exists; pass force=True"):
        mobman.identify(log, str(out))
    assert out.read_text() == "the user's own model\n"
    mobman.identify(log, str(out), force=True)
    assert out.read_text().startswith("#") or "theta" in out.read_text()


def test_identify_never_replaces_a_device_node(log):
    # /dev/full was replaced by a regular file (the rename) before.
    for force in (False, True):
        with pytest.raises(mobman.OutputError, match="not a regular file"):
            mobman.identify(log, "/dev/full", force=force)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_an_integrator_without_a_state_refuses_to_step():
    plant = mobman.Plant(mobman.load_robot())
    integ = mobman.Integrator(plant)
    with pytest.raises(mobman.InputError, match="call initialize"):  # was SIGSEGV
        integ.step_to(0.1)
    with pytest.raises(mobman.InputError, match="call initialize"):
        integ.state()
    integ.initialize(plant.default_state())
    with pytest.raises(mobman.InputError, match="must be a finite time"):
        integ.step_to(math.inf)
    assert integ.step_to(0.01).time == pytest.approx(0.01)
    with pytest.raises(mobman.InputError, match="before the integrator's time"):
        integ.step_to(0.0)


def test_a_state_of_another_plant_is_refused():
    robot = mobman.load_robot()
    mobile = mobman.Plant(robot)
    fixed = mobman.Plant(robot, fixed_base=True)
    alien = fixed.default_state()
    # Each was a Simbody assertion (SIGABRT).
    with pytest.raises(mobman.InputError, match="Plant.mass_matrix: the state was made by another"):
        mobile.mass_matrix(alien)
    with pytest.raises(mobman.InputError, match="Plant.set_configuration"):
        mobile.set_configuration(alien, [0.0] * len(mobile.coordinate_names))
    with pytest.raises(mobman.InputError, match="Integrator.initialize"):
        mobman.Integrator(mobile).initialize(alien)
    arm = mobman.ArmController(robot, start=START, goal=GOAL)
    with pytest.raises(mobman.InputError, match="run_closed_loop: the state was made by another"):
        mobman.run_closed_loop(fixed, arm, mobile.default_state(), 0.1)
    # The negative control: the plant's own state is taken.
    assert mobile.mass_matrix(mobile.default_state()).shape[0] == len(mobile.speed_names)


@pytest.mark.parametrize("payload", [1e6, 1e300])
def test_a_payload_beyond_the_mass_limit_is_refused(payload):
    with pytest.raises(mobman.InputError, match="payload_mass = .* kg, must be <= 100000 kg"):
        mobman.Plant(mobman.load_robot(), payload=payload)


def test_nan_overrides_are_refused_not_replaced_by_defaults():
    with pytest.raises(mobman.InputError, match="t_max"):
        mobman.run_navigation(t_max=math.nan)
    with pytest.raises(mobman.InputError, match="duration"):
        mobman.run_excitation(duration=math.nan)


def test_a_heading_the_metric_cannot_measure_is_refused():
    rm = mobman.Roadmap()
    goal = rm.label_pose(rm.labels[-1])
    with pytest.raises(mobman.InputError, match="start: its heading 1e\\+10 rad"):
        rm.query([0.8, 1.0, 1e10], [goal["x"], goal["y"], goal["theta"]])


INTERRUPTED = r"""
import os, signal, sys, threading, time
import mobman
START = [0.0, 0.3, 0.6, 0.2, 0.0]
GOAL = [0.8, 0.5, 0.6, -0.5, 0.8]
sent = []
def fire():
    time.sleep(1.0)
    sent.append(time.monotonic())
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=fire, daemon=True).start()
try:
    if sys.argv[1] == "closed_loop":
        robot = mobman.load_robot()
        plant = mobman.Plant(robot, fixed_base=True)
        s = plant.default_state()
        plant.set_configuration(s, START)
        arm = mobman.ArmController(robot, start=START, goal=GOAL)
        mobman.run_closed_loop(plant, arm, s, 50000.0)
    else:
        mobman.run_uub(trials=50, jobs=2)
    print("returned")
except KeyboardInterrupt:
    print("KeyboardInterrupt %.3f" % (time.monotonic() - sent[0]))
"""


@pytest.mark.parametrize("call", ["closed_loop", "uub"])
def test_ctrl_c_interrupts_a_long_call(call):
    # Both calls run for minutes; Ctrl-C was ignored until they returned.
    # The bound is a hang's, not a speed: the check runs every 0.1 s of the
    # computation (measured: 0.01-0.10 s on the development machine).
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", INTERRUPTED, call], capture_output=True,
                       text=True, timeout=60)
    assert r.stdout.startswith("KeyboardInterrupt"), r.stdout + r.stderr
    assert float(r.stdout.split()[1]) < 5.0, r.stdout
