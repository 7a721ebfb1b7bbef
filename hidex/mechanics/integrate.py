"""Projected forward integration of the object along a contact mode (docs/algorithm.md §5).

From a start pose, repeatedly project the twist toward the target onto the mode's
velocity cone, take a limited step, re-detect contacts, correct drift back onto held
contacts, and stop when the target is reached, the motion stalls, a new contact
appears (snapping onto it), a held contact is lost for good, the object penetrates, or
the robot can no longer hold it.

Deviations from the reference, deliberately:
- contacts are matched between steps by environment part and position (``track``), not
  by list index, so "same count but a different contact" is detected (B20);
- distances are signed (positive separated), so thresholds read |d| as in the reference.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from hidex.contact.frames import normal_rows
from hidex.contact.modes import is_full
from hidex.geometry.pose import PoseMetric, integrate_twist, limit_step, relative_twist
from hidex.mechanics.projection import project_velocity
from hidex.scene.types import Contacts
from hidex.tolerances import PENETRATION, PROJECTION

ContactSource = Callable[[np.ndarray], Contacts]
CONTACT_MEMO = 8192  # contact sets remembered per integrator (by exact pose) before the memo starts over


@dataclass(frozen=True)
class IntegrationSettings:
    """The reference's integration constants (docs/algorithm.md §5.1, Appendix A), in scenario units."""

    step: float = 0.04  # initial weighted step h
    max_steps: int = 150
    stop: float = 1e-4  # ‖ξ*‖ or ‖ξ‖ below this ends the motion
    recheck_distance: float = 0.2  # full robot re-check after moving this far (pose metric)
    back_and_forth: float = -1e-5  # ξ_prevᵀξ below this: the motion reversed
    shrink: float = 1.5
    min_step: float = 8e-4
    drift: float = PROJECTION  # held contact |d| above this triggers a correction; also projection success
    penetration: float = PENETRATION
    correction_iterations: int = 20
    correction_clip: float = 0.02
    target_separation: float = 1e-4
    regulariser: float = 1e-3
    lost_contact_depth: float = 0.042  # recover(): depth given to lost contacts (reference B21)
    track_distance: float = 0.1
    track_cos: float = 0.85
    # Adaptive step (not in the reference): after a clean step h grows by ``growth`` up to
    # ``max_growth``·step; a step that hits a new contact or penetrates is retried shorter, so
    # contact events are still resolved at the reference's step. max_growth = 1 is the reference.
    max_growth: float = 4.0
    growth: float = 1.5


class PathGuard(Protocol):
    """The robot's say along a path: chosen at the start, re-checked as the object moves."""

    def start(self, pose: np.ndarray, cs_mode: tuple[int, ...], twist: np.ndarray, contacts: Contacts) -> bool:
        ...

    def check(
        self, pose: np.ndarray, cs_mode: tuple[int, ...], twist: np.ndarray, contacts: Contacts, full: bool
    ) -> bool:
        ...


@dataclass
class IntegrationResult:
    path: list[np.ndarray]  # poses, starting with the start pose
    contacts: Contacts  # at the last pose


def track(old: Contacts, new: Contacts, distance: float, cos: float) -> list[int] | None:
    """For each new contact the index of the first matching old one (same part, close, similar normal).

    None when some new contact matches none: it is a new contact. Plain floats, scanning old
    contacts in order and stopping at the first match: for the ≤ 12 contacts of a step this
    is ~4x faster than the numpy all-pairs form it replaced (``tests/test_integration_fast_paths.py``
    checks the two agree), and it runs once per integration step.
    """
    if len(new) == 0:
        return []
    if len(old) == 0:
        return None
    candidates = list(zip(old.parts.tolist(), old.points.tolist(), old.normals.tolist()))
    out = []
    for part, (px, py, pz), (nx, ny, nz) in zip(new.parts.tolist(), new.points.tolist(), new.normals.tolist()):
        for j, (old_part, (ox, oy, oz), (mx, my, mz)) in enumerate(candidates):
            if old_part != part:
                continue
            dx, dy, dz = px - ox, py - oy, pz - oz
            if math.sqrt(dx * dx + dy * dy + dz * dz) < distance and nx * mx + ny * my + nz * mz > cos:
                out.append(j)
                break
        else:
            return None
    return out


def restrict(mode: tuple[int, ...], k_old: int, index: list[int]) -> tuple[int, ...]:
    """The mode entries of old contacts ``index``, in the new contacts' order."""
    cs = tuple(mode[i] for i in index)
    if len(mode) != 3 * k_old or k_old == 0:
        return cs
    ss = tuple(v for i in index for v in mode[k_old + 2 * i : k_old + 2 * i + 2])
    return cs + ss


def _held(mode: tuple[int, ...], k: int) -> list[int]:
    return [i for i in range(k) if mode[i] == 0]


def _norm(xi: np.ndarray) -> float:
    """``np.linalg.norm`` of a twist, bit for bit (it is ``sqrt(x·x)``), without its per-call overhead."""
    return math.sqrt(float(xi.dot(xi)))


class Integrator:
    def __init__(self, contacts: ContactSource, metric: PoseMetric, characteristic_length: float = 1.0,
                 settings: IntegrationSettings = IntegrationSettings(), plane_normal: np.ndarray | None = None):
        self.contacts = contacts
        self.metric = metric
        self.length = characteristic_length
        self.s = settings
        self._memo: dict[bytes, Contacts] = {}
        # Planar motion (``plane_normal`` n, object frame): body twists keep v ⊥ n and ω ∥ n. An
        # object turned only about the plane's normal sees it fixed in its frame, so the projector
        # is constant.
        self._planar: np.ndarray | None = None
        if plane_normal is not None:
            n = np.asarray(plane_normal, dtype=float) / np.linalg.norm(plane_normal)
            P = np.zeros((6, 6))
            P[:3, :3] = np.eye(3) - np.outer(n, n)
            P[3:, 3:] = np.outer(n, n)
            self._planar = P

    def contacts_at(self, pose: np.ndarray) -> Contacts:
        """The contact source at ``pose``, memoised by the exact pose (the source is a function of it).

        Extensions from one node often repeat their first steps exactly, and a snap or a drift
        correction starts from the pose just queried: 26 % of the queries in a peg_out_hole
        search (seed 7) repeat one. The arrays are made read-only, since the sets are shared.
        """
        key = np.asarray(pose, dtype=float).tobytes()
        hit = self._memo.get(key)
        if hit is None:
            hit = self.contacts(pose)
            for array in (hit.points, hit.normals, hit.distances, hit.parts):
                array.flags.writeable = False
            if len(self._memo) >= CONTACT_MEMO:
                self._memo.clear()
            self._memo[key] = hit
        return hit

    def in_plane(self, xi: np.ndarray) -> np.ndarray:
        """``xi`` without its out-of-plane part (unchanged for 3-D motion)."""
        return xi if self._planar is None else self._planar @ xi

    # ---- contact correction (§5.4) ----
    def velocity_correction(self, contacts: Contacts) -> np.ndarray:
        """Twist that moves every contact to a separation of ``target_separation``."""
        N = normal_rows(contacts.points, contacts.normals)
        delta = self.s.target_separation - contacts.distances
        return self.in_plane(np.linalg.solve(N.T @ N + self.s.regulariser * np.eye(6), N.T @ delta))

    def project_to_contact(self, pose: np.ndarray) -> tuple[np.ndarray, Contacts, bool]:
        """Move ``pose`` until every contact lies within the drift band (at most 20 corrections)."""
        c = self.contacts_at(pose)
        if len(c) == 0:
            return pose, c, False
        for _ in range(self.s.correction_iterations):
            if np.all(np.abs(c.distances) <= self.s.drift):
                return pose, c, True
            xi = self.velocity_correction(c)
            n = _norm(xi)
            if n > self.s.correction_clip:
                xi *= self.s.correction_clip / n
            pose = integrate_twist(pose, xi)
            c = self.contacts_at(pose)
        return pose, c, False

    def _recover(self, prev: Contacts, mode: tuple[int, ...], index: list[int]) -> np.ndarray:
        k = len(prev)
        lost = [i for i in _held(mode, k) if i not in index]
        pts = np.vstack((prev.points[lost], prev.points[index]))
        nrm = np.vstack((prev.normals[lost], prev.normals[index]))
        dist = np.concatenate((np.full(len(lost), -self.s.lost_contact_depth), prev.distances[index]))
        return self.velocity_correction(Contacts(pts, nrm, dist, np.zeros(len(dist), dtype=int)))

    # ---- the loop (§5.2) ----
    def run(
        self,
        start: np.ndarray,
        target: np.ndarray,
        start_contacts: Contacts,
        mode: tuple[int, ...],
        guard: PathGuard | None = None,
    ) -> IntegrationResult:
        s = self.s
        x = np.asarray(start, dtype=float)
        prev = start_contacts
        path = [x]
        xi_prev = np.zeros(6)
        x_check: np.ndarray | None = None
        h = s.step
        h_max = s.step * s.max_growth
        for step in range(s.max_steps):
            k = len(prev)
            xi_target = relative_twist(x, target)
            if _norm(xi_target) < s.stop:
                break
            full = is_full(mode, k)
            if not full and len(mode) != k:
                break
            xi = self.in_plane(project_velocity(xi_target, prev, mode))
            if _norm(xi) < s.stop or float(xi_prev @ xi) < s.back_and_forth:
                break
            if guard is not None:
                cs = tuple(mode[:k])
                if step == 0 and not guard.start(x, cs, xi, prev):
                    break
                full_check = x_check is None or self.metric(x, x_check) > s.recheck_distance
                if full_check:
                    x_check = x
                if not guard.check(x, cs, xi, prev, full_check):
                    break
            xi = limit_step(xi, h, self.length)
            x_new = integrate_twist(x, xi)
            c = self.contacts_at(x_new)
            index = track(prev, c, s.track_distance, s.track_cos)
            if index is None and h > s.step:
                h = max(s.step, h / 2.0)  # approach the new contact at the reference's step
                continue
            if index is None:
                # (b) a new contact: snap onto it and end the extension there
                snapped, at_snapped, ok = self.project_to_contact(x_new)
                if ok:
                    path.append(snapped)
                    prev = at_snapped
                break
            held = _held(mode, k)
            lost = [i for i in held if i not in index]
            if lost:
                # (c) a held contact disappeared
                if h < s.min_step:
                    x_new = integrate_twist(x_new, self._recover(prev, mode, index))
                    c = self.contacts_at(x_new)
                    index = track(prev, c, s.track_distance, s.track_cos)
                    if index is None or any(i not in index for i in held):
                        # The reference resets h and retries from the same pose, which replays the
                        # same shrink sequence until max_steps: the path ends here either way.
                        break
                else:
                    h /= s.shrink
                    continue
            new_mode = restrict(mode, k, index)
            clean = True
            if len(c) and len(c) == k and any(
                abs(c.distances[j]) > s.drift for j in range(len(c)) if new_mode[j] == 0
            ):
                # (a) drift off the held contacts: correct, the contacts must stay the same
                x_new, c2, ok = self.project_to_contact(x_new)
                index2 = track(c, c2, s.track_distance, s.track_cos) if ok else None
                if not ok or index2 is None or len(c2) != len(c):
                    break
                new_mode = restrict(new_mode, len(c), index2)
                c = c2
                clean = False
            if len(c) and np.any(np.abs(c.distances) > s.penetration):
                if h > s.step:
                    h = max(s.step, h / 2.0)
                    continue
                break
            if clean and len(c) == k:
                h = min(h * s.growth, h_max)
            x, prev, mode, xi_prev = x_new, c, new_mode, xi
            path.append(x)
        return IntegrationResult(path, prev)
