"""A scenario made ready to search, built once (OMPL's problem definition): HiDex, CMGMP and the
verifier each start from one, so the ``Task`` they ask is built in one place with the same options."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hidex.robots import make_robot
from hidex.robots.base import RobotModel
from hidex.scenario.model import Scenario
from hidex.scenario.working_units import in_working_units
from hidex.scene import Scene
from hidex.search.states import Clock, SearchSettings
from hidex.search.task import Task


@dataclass(frozen=True)
class Problem:
    """The scenario in the planner's working unit, its scene and robot, and the search settings.

    ``units`` is the scenario's own unit, the one results are returned in.
    """

    scenario: Scenario
    units: str
    scene: Scene = field(repr=False)
    robot: RobotModel = field(repr=False)
    settings: SearchSettings = SearchSettings()

    @staticmethod
    def of(scenario: Scenario, settings: SearchSettings | None = None) -> Problem:
        working = in_working_units(scenario)
        return Problem(working, scenario.units, Scene.from_scenario(working), make_robot(working),
                       settings or SearchSettings())

    def task(self, rng: np.random.Generator, clock: Clock | None = None) -> Task:
        """The planner's window on scene and robot, with the settings' reference switches."""
        s = self.settings
        return Task(self.scenario, self.scene, self.robot, rng, clock, not s.reference_ignore_initial_contacts,
                    s.reference_free_motion)
