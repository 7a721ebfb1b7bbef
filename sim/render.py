"""Keyframe strips and videos of a plan or a simulated run, rendered headless with TinyRenderer.

A strip is a row of frames like the paper's Fig. 6–7: the object and the robot at evenly
spaced plan steps (always the first and the last). Frames are drawn in a fresh pybullet
world with the robot placed kinematically (no physics). Videos: ``.gif`` with Pillow;
``.mp4`` with imageio's ffmpeg plugin, an optional extra (``pip install hidex[video]``).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hidex.sim._pybullet import pb
from PIL import Image, ImageDraw

from hidex.errors import HidexError
from hidex.hardware.prepare import PreparedRun
from hidex.plan import Plan
from hidex.robots.base import RobotModel
from hidex.robots.ddhand import DDHandModel
from hidex.scenario.model import Scenario
from hidex.sim.simulation import Recording, SimSettings, build_robot_body
from hidex.sim.world import World

FRAME_SIZE = (400, 300)
KEYFRAMES = 6
VIDEO_FPS = 20


@dataclass(frozen=True)
class Frame:
    object_pose: np.ndarray  # scenario units
    joints: np.ndarray | None  # wire joints of the robot, None = not drawn
    label: str


IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


def check_image_path(path: Path) -> None:
    """Refuse a keyframe file we cannot write, before anything runs."""
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        raise HidexError(f"--render {path}: the file must end in {', '.join(IMAGE_SUFFIXES)}")


def check_video_path(path: Path) -> None:
    """Refuse a video file we cannot write, before anything runs."""
    if path.suffix == ".gif":
        return
    if path.suffix != ".mp4":
        raise HidexError(f"--video {path}: the file must end in .mp4 or .gif")
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        raise HidexError(f"--video {path}: .mp4 needs imageio-ffmpeg (pip install 'hidex[video]'); "
                         "or write a .gif")


class Camera:
    """A fixed view of the scene: side-on for the DDHand's x–z plane, from above at an angle otherwise."""

    def __init__(self, scenario: Scenario, robot: RobotModel, size: tuple[int, int] = FRAME_SIZE):
        m = scenario.metres_per_unit
        start, goal = scenario.start[:3] * m, scenario.goal.pose[:3] * m
        target = 0.5 * (start + goal)
        extent = max(4.0 * scenario.object.shape.bounding_radius() * m, 1.6 * float(np.linalg.norm(goal - start)))
        if isinstance(robot, DDHandModel):  # side-on, the fingers' plane; the hand at the top
            hand = np.asarray(robot.spec.hand_pose[:3]) / robot.scale
            low = min(start[2], goal[2]) - 0.01
            target[2] = 0.5 * (low + hand[2])
            extent = max(extent, 1.9 * (hand[2] - low))
            yaw, pitch = 0.0, -5.0
        else:
            yaw, pitch, extent = 20.0, -65.0, 1.3 * extent
        self.size = size
        self.view = pb.computeViewMatrixFromYawPitchRoll(target.tolist(), extent, yaw, pitch, 0.0, 2)
        self.projection = pb.computeProjectionMatrixFOV(40.0, size[0] / size[1], 0.01 * extent, 20.0 * extent)

    def image(self, client: int) -> np.ndarray:
        w, h = self.size
        _, _, rgba, _, _ = pb.getCameraImage(w, h, self.view, self.projection, renderer=pb.ER_TINY_RENDERER,
                                             lightDirection=[0.4, -1.0, 1.5], shadow=0, physicsClientId=client)
        return np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]


def render_frames(scenario: Scenario, robot: RobotModel, frames: list[Frame],
                  size: tuple[int, int] = FRAME_SIZE) -> list[np.ndarray]:
    """RGB images (h, w, 3) of ``frames``."""
    with World(scenario, 1e-3) as world:
        body = build_robot_body(world, robot, scenario, SimSettings())
        camera = Camera(scenario, robot, size)
        images = []
        for frame in frames:
            world.set_object_pose(frame.object_pose)
            if frame.joints is not None:
                body.reset(frame.joints)
            images.append(camera.image(world.client))
        return images


def strip(images: list[np.ndarray], labels: list[str]) -> Image.Image:
    """The frames side by side, each with its label, separated by a thin white gap."""
    h, w = images[0].shape[:2]
    gap = 4
    out = Image.new("RGB", (len(images) * (w + gap) - gap, h), "white")
    draw = ImageDraw.Draw(out)
    for i, (image, label) in enumerate(zip(images, labels)):
        out.paste(Image.fromarray(image), (i * (w + gap), 0))
        draw.text((i * (w + gap) + 6, 6), label, fill=(0, 0, 0))
    return out


def write_keyframes(path: Path, scenario: Scenario, robot: RobotModel, frames: list[Frame]) -> None:
    check_image_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    strip(render_frames(scenario, robot, frames), [f.label for f in frames]).save(path)


def write_video(path: Path, scenario: Scenario, robot: RobotModel, recording: Recording,
                fps: float = VIDEO_FPS) -> None:
    """Every recorded sample closest to 1/fps apart, as a .gif (Pillow) or .mp4 (imageio-ffmpeg)."""
    check_video_path(path)
    times = np.asarray(recording.times)
    if len(times) == 0:
        raise HidexError(f"--video {path}: the run recorded nothing to show")
    wanted = np.arange(0.0, times[-1] + 1e-9, 1.0 / fps)
    picks = np.unique(np.clip(np.searchsorted(times, wanted), 0, len(times) - 1))
    frames = [Frame(recording.object_poses[i], recording.joints[i], f"{times[i]:.2f} s") for i in picks]
    images = render_frames(scenario, robot, frames)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".gif":
        first, *rest = [Image.fromarray(a) for a in images]
        first.save(path, save_all=True, append_images=rest, duration=int(1000 / fps), loop=0)
        return
    import imageio.v2 as imageio

    imageio.mimwrite(path, images, fps=fps, macro_block_size=1)


def _spread(count: int, available: int) -> list[int]:
    return sorted(set(np.linspace(0, available - 1, min(count, available)).round().astype(int).tolist()))


def run_keyframes(recording: Recording, prepared: PreparedRun, count: int = KEYFRAMES) -> list[Frame]:
    """Frames of the simulated run at evenly spaced plan steps (the time each step is reached)."""
    _, step_times = prepared.timeline()
    times = np.asarray(recording.times)
    if len(times) == 0:  # stopped before the first sample: draw where it started
        return [Frame(prepared.fingertips.object_poses[0], prepared.trajectory.positions[0], "start (no motion)")]
    frames = []
    for step in _spread(count, len(step_times)):
        i = int(np.clip(np.searchsorted(times, step_times[step]), 0, len(times) - 1))
        frames.append(Frame(recording.object_poses[i], recording.joints[i], f"step {step}  {times[i]:.1f} s"))
    return frames


def plan_keyframes(plan: Plan, robot: RobotModel, count: int = KEYFRAMES) -> list[Frame]:
    """Frames of the plan itself: each chosen step's pose with its fingers where the plan puts them."""
    frames = []
    metres = 1.0 / getattr(robot, "scale", 1.0) if isinstance(robot, DDHandModel) else robot.metres_per_unit
    for step in _spread(count, len(plan.steps)):
        s = plan.steps[step]
        points = np.array([np.full(3, np.nan) if f is None else f.point for f in s.fingers])
        normals = np.array([np.zeros(3) if f is None else f.normal for f in s.fingers])
        tips = np.asarray(robot.fingertip_positions(s.pose, points, normals), dtype=float) * metres
        if robot.kind == "free_spheres":  # no park point: a free sphere is drawn out of sight
            tips = np.where(np.isfinite(tips), tips, -100.0)
        ik = robot.inverse_kinematics(tips[None])
        frames.append(Frame(s.pose, ik.joints[0] if ik.ok[0] else None, f"step {step}"))
    return frames



def write_plan_keyframes(path: Path, plan: Plan, scenario: Scenario) -> None:
    """``hidex-plan --render``: the plan's keyframes (no physics)."""
    from hidex.robots import make_robot

    robot = make_robot(scenario)
    write_keyframes(path, scenario, robot, plan_keyframes(plan, robot))
