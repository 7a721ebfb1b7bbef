"""The pybullet world: units, gravity from the weight wrench, object pose round trips, robot bodies."""

import numpy as np
import pybullet as pb
import pytest

from hidex.robots import make_robot
from hidex.scenario import load
from hidex.sim.simulation import SimSettings, Simulation, build_robot_body
from hidex.sim.world import STANDARD_GRAVITY, World, gravity_and_centre


def test_weight_in_newtons_gives_mass_and_gravity_direction():
    gravity, mass, centre = gravity_and_centre(np.array([0.1, 0, 0, 0, 0, 0]), 0.01)
    assert mass == pytest.approx(0.1 / STANDARD_GRAVITY)
    assert np.allclose(gravity, [STANDARD_GRAVITY, 0, 0]) and np.allclose(centre, 0)


def test_weight_torque_places_the_centre_of_mass_on_its_line_of_action():
    f = np.array([0.0, 0.0, -2.0])
    c = np.array([0.3, -0.1, 0.0])
    _, _, centre = gravity_and_centre(np.concatenate((f, np.cross(c, f))), 1.0)
    assert np.allclose(centre, c)


@pytest.mark.parametrize("name", ["occluded_grasp", "peg_in_hole_side", "passage_6"])
def test_object_pose_round_trips_and_the_object_rests_where_the_scenario_starts(name):
    s = load(name)
    with World(s, 1e-3) as world:
        assert np.allclose(world.object_pose(), s.start, atol=1e-9)
        pose = s.start.copy()
        pose[:3] += [0.3, -0.2, 0.5]
        world.set_object_pose(pose)
        assert np.allclose(world.object_pose(), pose, atol=1e-9)
        world.set_object_pose(s.start)
        for _ in range(200):
            world.step()
        assert np.linalg.norm(world.object_pose()[:3] - s.start[:3]) < 0.06  # settles (the peg onto its hole wall)


def test_gravity_follows_the_scenario_and_the_object_falls_that_way():
    s = load("peg_in_hole_side")  # gravity along +x
    with World(s, 1e-3) as world:
        assert np.allclose(world.gravity / STANDARD_GRAVITY, [1, 0, 0])
        assert pb.getDynamicsInfo(world.object, -1, physicsClientId=world.client)[0] == pytest.approx(0.1 / 9.81)


@pytest.mark.parametrize("name", ["occluded_grasp", "peg_in_hole_upward"])
def test_the_simulated_hand_puts_its_rods_where_the_model_forward_kinematics_does(name):
    s = load(name)
    robot = make_robot(s)
    rng = np.random.default_rng(3)
    with World(s, 1e-3) as world:
        body = build_robot_body(world, robot, s, SimSettings())
        g = robot.geometry
        for _ in range(4):
            tips = robot.park_positions() * robot.metres_per_unit - [0, 0, 0.01] + rng.uniform(-0.004, 0.004, (2, 3))
            ik = robot.inverse_kinematics(tips[None])
            assert ik.ok[0]
            body.reset(ik.joints[0])
            fk = robot.forward_kinematics(ik.joints)[0]
            for finger, link in enumerate(body.rods):
                position, orientation = pb.getLinkState(body.body, link, computeForwardKinematics=1,
                                                        physicsClientId=world.client)[4:6]
                R = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
                rod = np.array(position) + R @ np.array([g.end_offset_x, 0.0, -g.end_offset_z])
                assert np.allclose(rod, fk[finger], atol=1e-9)
            assert np.allclose(body.state(), ik.joints[0], atol=1e-9)


def test_delta_fingertips_map_carriages_through_the_true_kinematics():
    s = load("passage_6")
    robot = make_robot(s)
    centres = robot.park_positions() * robot.metres_per_unit + np.array([0.005, -0.004, -0.01])
    joints = robot.inverse_kinematics(centres[None]).joints
    with World(s, 1e-3) as world:
        body = build_robot_body(world, robot, s, SimSettings())
        body.reset(joints[0])
        assert np.allclose(body.state().reshape(-1, 3), centres, atol=1e-9)
        assert np.allclose(body.to_joints(body.state()[None]), joints, atol=1e-9)


def test_the_servo_holds_a_free_space_target_and_the_clock_counts_ticks():
    s = load("cube_reorient")
    robot = make_robot(s)
    tips = robot.park_positions() * robot.metres_per_unit - np.array([[0, 0, 0.02], [0, 0, 0.02]])
    q = robot.inverse_kinematics(tips[None]).joints[0]
    with Simulation(s, robot, 12_000.0) as sim:
        sim.dynamics.reset(q)
        target = q + np.array([0.02, -0.01, 0.0, 0.01])
        sim.dynamics.step(np.repeat(target[None], 1200, axis=0))
        assert sim.dynamics.ticks == 1200
        assert np.abs(sim.dynamics.positions - target).max() < 3e-3  # the light links' weight is the only load
        assert sim.dynamics.real_time_factor > 0 and len(sim.recording.times) == 5  # 50 Hz


def test_rods_roll_freely_on_a_face_and_resist_its_spin():
    # a face turning about a rod's axis rolls on the line contact: pybullet's (isotropic) rolling
    # friction there held a tipping cube back by a torque of the order of its weight's
    s = load("cube_reorient")
    robot = make_robot(s)
    with World(s, 1e-3) as world:
        body = build_robot_body(world, robot, s, SimSettings())
        for link in body.rods:
            info = pb.getDynamicsInfo(body.body, link, physicsClientId=world.client)
            assert info[6] == 0.0 and info[7] == pytest.approx(robot.geometry.tip_radius * s.friction.robot)
        assert body.normal_forces(world.object).tolist() == [0.0, 0.0]  # parked: off the cube



def test_the_host_watchdog_of_a_simulation_allows_for_physics_slower_than_real_time():
    import dataclasses

    from hidex.hardware.config import default_config
    from hidex.sim.simulation import SIM_FEEDBACK_TIMEOUT_S, SIM_REPLY_TIMEOUT_S, simulated_host_config

    config = default_config("ddhand")  # 0.25 s: a real drive's feedback never pauses that long
    simulated = simulated_host_config(config)
    assert simulated.safety.feedback_timeout_s == SIM_FEEDBACK_TIMEOUT_S > config.safety.feedback_timeout_s
    assert dataclasses.replace(simulated, safety=config.safety) == config  # nothing else changes
    patient = dataclasses.replace(config, safety=dataclasses.replace(config.safety, feedback_timeout_s=5.0))
    assert simulated_host_config(patient).safety.feedback_timeout_s == 5.0  # a rig's longer watchdog stays
    delta = default_config("delta_array")
    assert simulated_host_config(delta).stream.reply_timeout_s == SIM_REPLY_TIMEOUT_S > delta.stream.reply_timeout_s


@pytest.mark.parametrize("pressing", [(0.7, 0.36), (0.3, 0.3)])
def test_a_rod_pressed_into_a_face_presses_with_the_grip_models_force_whatever_its_contact_manifold(pressing):
    # flip_pinch seed 8's grasp: finger 1 on the plate's top face, finger 2 on its +x face. With a
    # cylinder rod pybullet's manifold has 4 points on the top face and 1 on the side, so the same
    # cover presses 3.1x and 0.9x the commanded force (2.2 N for 0.71 N); the default chain is linear
    from hidex.hardware.config import default_config
    from hidex.sim.ddhand_body import ServoGains

    s = load("flip_pinch")
    robot = make_robot(s)
    grip = default_config("ddhand").grip
    points = np.array([[-0.93, 0.0, 0.5], [1.7, 0.0, -0.16]])
    normals = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
    depth = np.array(pressing) / grip.stiffness / s.metres_per_unit - robot.contact_overlap
    tips = (robot.fingertip_positions(s.start, points, normals) + depth[:, None] * normals) * s.metres_per_unit
    ik = robot.inverse_kinematics(tips[None])
    assert ik.ok[0]
    assert ServoGains().rod_spheres == 9  # the faithful rod is the default
    with Simulation(s, robot, 12_000.0, SimSettings()) as sim:
        sim.dynamics.reset(ik.joints[0])
        sim.dynamics.step(np.repeat(ik.joints[0][None], 1800, axis=0))  # 0.15 s
        forces = sim.body.normal_forces(sim.world.object)
        counts = [len(pb.getContactPoints(sim.body.body, sim.world.object, linkIndexA=link,
                                          physicsClientId=sim.world.client)) for link in sim.body.rods]
    assert counts == [9, 9]  # the whole rod on each face
    assert np.allclose(forces, pressing, rtol=0.15)


def test_importing_the_simulation_prints_nothing():
    """pybullet's build-time banner stays off a command's stderr, which carries its errors only."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", "import hidex.sim.world"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stderr == "" and done.stdout == ""
