"""The planner's geometric tolerances, each named once (working units: docs/algorithm.md §3).

They are absolute lengths, tuned on the reference's tasks (centimetres, or unitless objects about
one unit across); ``hidex.scenario.working_units`` plans every scenario in those units so that
they mean the same in any. Whoever checks against the planner's thresholds — the scenario's
checks, the scene's touch band, the integrator, the plan verifier — imports them from here.
"""

PENETRATION = 0.05  # the planner abandons a motion that penetrates deeper than this
PROJECTION = 0.02  # a projection onto a contact succeeds within this; a held contact drifting farther is corrected
