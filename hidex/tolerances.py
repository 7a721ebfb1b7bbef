"""The planner's geometric tolerances, each named once (working units: docs/algorithm.md §3).

They are absolute lengths, tuned on the reference's tasks (centimetres, or unitless objects about
one unit across); ``hidex.scenario.working_units`` plans every scenario in those units so that
they mean the same in any. Whoever checks against the planner's thresholds — the scenario's
checks, the scene's touch band, the integrator, the plan verifier, Level 3's controls — imports them from here.
"""

PENETRATION = 0.05  # the planner abandons a motion that penetrates deeper than this
PROJECTION = 0.02  # a projection onto a contact succeeds within this; a held contact drifting farther is corrected
# The plan verifier's friction cones: pyramids of this many sides inscribed in the circular cone (a
# multiple of 4, so they contain the search's four-sided ones); forces the controls compute on the
# circular cones stay within cos(π / CONE_SIDES) of μ, so they lie inside them
CONE_SIDES = 16
