"""The motivational subsystem: the motivational vector and the processes that change it."""

from missionctl.motivation.vector import MotivationalVector

__all__ = ["MotivationalVector"]
