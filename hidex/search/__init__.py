"""The HiDex search: Level 1 (object poses and contact modes), Level 2 (robot contacts), Level 3 (controls)."""

from hidex.search.planner import PlanResult, plan_scenario
from hidex.search.states import SearchSettings

__all__ = ["PlanResult", "SearchSettings", "plan_scenario"]
