"""Device-side protocol peers: a mock DDHand drive (CAN FD) and mock delta modules (serial).

They speak the wire protocols of ``hidex.hardware`` exactly as firmware would, keep the
set-point queue and the watchdog, play targets on their own (simulated) clock and move
their joints through a replaceable ``JointDynamics``; faults can be injected on demand.
"""
