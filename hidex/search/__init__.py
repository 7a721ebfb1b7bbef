"""The HiDex search: Level 1 (object poses and contact modes), Level 2 (robot contacts), Level 3 (controls)."""

from hidex.search.planner import HiDex, plan_scenario
from hidex.search.planners import PLANNERS, Planner, planner_for
from hidex.search.problem import Problem
from hidex.search.result import PlanResult, PlanStatistics, PlanStatus, Progress
from hidex.search.states import SearchSettings
from hidex.search.termination import Termination

__all__ = ["HiDex", "PLANNERS", "PlanResult", "PlanStatistics", "PlanStatus", "Planner", "Problem", "Progress",
           "SearchSettings", "Termination", "plan_scenario", "planner_for"]
