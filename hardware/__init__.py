"""The execution stack: plan → fingertips → joints → retiming → pre-flight → driver → robot, logged.

See docs/execution.md. ``write_plan_scene`` is the entry point the planner uses to write a
plan as a Foxglove-replayable MCAP file.
"""

from hidex.hardware.run_log import write_plan_scene

__all__ = ["write_plan_scene"]
