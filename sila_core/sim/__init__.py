"""The simulator: the hand in PyBullet with a PD motor per joint (`hand_sim`), its control step
through PyBullet's C API (`pybullet_capi`) and the hand's self-contact measured by PyBullet's own
distances (`contact`). It sits above `sila_core.model` (the hand as data and kinematics)."""

from sila_core.sim.hand_sim import HandSim, HandState, SimConfig

__all__ = ["HandSim", "HandState", "SimConfig"]
