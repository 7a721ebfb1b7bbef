"""The pybullet mock robots and the simulated runs (docs/simulation.md).

pybullet loads with the physics modules (``hidex.sim._pybullet``), not with the package:
the protocol peers (``hidex.sim.peers``) run without it.
"""
