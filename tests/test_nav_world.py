"""The embedded world: map files, the house map, the robot base, people, collisions."""

import math

import numpy as np
import pytest

from plansys.errors import ConfigError
from plansys.skills.navigation.map_io import house_map, load_map, write_pgm
from plansys.skills.navigation.people import Person
from plansys.skills.navigation.robot import DiffDriveRobot, Limits
from plansys.skills.navigation.world import HOME_POSE, PERSON_POSITION, World


def write_map(tmp_path, image, **meta):
    write_pgm(tmp_path / "m.pgm", image)
    fields = {
        "image": "m.pgm",
        "resolution": 0.1,
        "origin": "[-1.0, -2.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    fields.update(meta)
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return tmp_path / "m.yaml"


def test_map_yaml_and_pgm_follow_map_server_conventions(tmp_path):
    img = np.full((4, 5), 254, dtype=np.uint8)  # white = free
    img[0, 0] = 0  # black, first image row = top of the map
    img[3, 4] = 205  # grey = unknown
    m = load_map(write_map(tmp_path, img))
    assert (m.rows, m.cols, m.resolution, m.origin_x, m.origin_y) == (4, 5, 0.1, -1.0, -2.0)
    assert m.grid[3, 0] == 100  # top-left pixel -> highest row index
    assert m.grid[0, 4] == -1
    assert (m.grid == 0).sum() == 18
    neg = load_map(write_map(tmp_path, img, negate=1))
    assert neg.grid[3, 0] == 0 and neg.grid[3, 1] == 100


def test_ascii_pgm_and_bad_files(tmp_path):
    (tmp_path / "a.pgm").write_text("P2\n# comment\n2 2\n255\n0 254\n254 254\n")
    (tmp_path / "a.yaml").write_text("image: a.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n")
    m = load_map(tmp_path / "a.yaml")
    assert m.grid[1, 0] == 100 and m.grid[0, 0] == 0
    with pytest.raises(ConfigError):
        load_map(tmp_path / "missing.yaml")
    (tmp_path / "b.yaml").write_text("image: a.pgm\norigin: [0, 0, 0]\n")
    with pytest.raises(ConfigError, match="resolution"):
        load_map(tmp_path / "b.yaml")


def test_house_map_has_the_study_scenario():
    m = house_map()
    assert m.resolution == 0.05
    world = World(m)
    hx, hy, _ = HOME_POSE
    px, py = PERSON_POSITION
    assert math.hypot(px - hx, py - hy) == pytest.approx(3.5)
    # free line of sight between home and person, and room around the person to turn
    for s in np.linspace(0.0, 1.0, 80):
        assert world.clearance(hx + s * (px - hx), hy + s * (py - hy)) > 0.6
    assert world.clearance(px, py) > 1.9
    assert m.occupied.sum() > 5000 and m.unknown.sum() > 0  # walls, furniture, outside


def test_robot_respects_velocity_and_acceleration_limits():
    r = DiffDriveRobot(limits=Limits(max_vel_x=0.3, max_vel_theta=1.5, acc_lim_x=3.0, acc_lim_theta=4.0))
    r.command(1.0, 5.0)
    r.step(0.05)
    assert r.v == pytest.approx(0.15) and r.w == pytest.approx(0.2)  # acceleration-limited
    for _ in range(20):
        r.step(0.05)
    assert r.v == pytest.approx(0.3) and r.w == pytest.approx(1.5)  # velocity-limited
    r.command(-1.0, 0.0)  # min_vel_x 0: no reversing
    for _ in range(5):
        r.step(0.05)
    assert r.v == 0.0


def test_robot_kinematics_straight_and_arc():
    r = DiffDriveRobot(limits=Limits(acc_lim_x=1e9, acc_lim_theta=1e9))
    r.command(0.3, 0.0)
    for _ in range(10):
        r.step(0.1)
    assert (r.x, r.y) == (pytest.approx(0.3), pytest.approx(0.0))
    r = DiffDriveRobot(limits=Limits(acc_lim_x=1e9, acc_lim_theta=1e9))
    r.command(0.3, 0.3)  # circle of radius 1 m: a quarter turn in pi/2 / 0.3 s
    steps = 100
    for _ in range(steps):
        r.step(math.pi / 2 / 0.3 / steps)
    assert (r.x, r.y, r.yaw) == (pytest.approx(1.0), pytest.approx(1.0), pytest.approx(math.pi / 2))


def test_robot_records_its_first_nonzero_command():
    r = DiffDriveRobot()
    r.command(0.0, 0.0, sim_time=1.0)
    assert r.first_cmd_wall is None
    r.command(0.1, 0.0, sim_time=2.5)
    first = r.first_cmd_wall
    r.command(0.2, 0.0, sim_time=3.0)
    assert first is not None and r.first_cmd_wall == first and r.first_cmd_sim == 2.5


def test_collisions_are_recorded_once_per_contact():
    world = World(robot_pose=(-1.0, -3.0, 0.0), people=[Person("p", -0.4, -3.0)])
    world.robot.limits = Limits(acc_lim_x=1e9)
    world.robot.command(0.3, 0.0)
    for _ in range(10):
        world.step(0.1)
    assert [(c.kind, c.other) for c in world.collisions] == [("person", "p")]
    west_wall = World(robot_pose=(-5.2, -3.0, math.pi))  # the west wall is at x = -5.5
    west_wall.robot.limits = Limits(acc_lim_x=1e9)
    west_wall.robot.command(0.3, 0.0)
    for _ in range(10):
        west_wall.step(0.1)
    assert [c.kind for c in west_wall.collisions] == ["wall"]


def walkers(seed):
    world = World(seed=seed, people=[])
    world.add_walker("a", [(-3.0, -3.0), (3.0, -3.0)])
    world.add_walker("b", [(3.0, -3.1), (-3.0, -3.1)])
    for _ in range(40):
        world.step(0.1)
    return world


def test_walkers_are_deterministic_from_the_seed_and_avoid_each_other():
    w1, w2, w3 = walkers(7), walkers(7), walkers(8)
    assert [(p.x, p.y) for p in w1.people] == [(p.x, p.y) for p in w2.people]
    assert [p.desired_speed for p in w1.people] != [p.desired_speed for p in w3.people]
    a, b = w1.people
    assert 0.3 <= a.desired_speed <= 2.5 and 0.35 <= a.radius <= 0.4
    # walking head-on 0.1 m apart, the social force pushes them apart sideways
    assert abs(a.y - b.y) > 0.3
    # people advance at 25 Hz: 4 s -> exactly 100 sub-steps
    assert w1._people_time == pytest.approx(4.0)


def test_shipped_house_map_is_what_the_generator_writes(tmp_path):
    import importlib.util

    from plansys.skills.navigation.map_io import MAPS_DIR

    spec = importlib.util.spec_from_file_location("make_house_map", MAPS_DIR / "make_house_map.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    gen.main(str(tmp_path))
    for name in ("house.pgm", "house.yaml"):
        assert (tmp_path / name).read_bytes() == (MAPS_DIR / name).read_bytes(), name
