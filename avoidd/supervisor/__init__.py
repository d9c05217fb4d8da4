"""Pure supervisor: the modes and their transition table, the guards, the mission controller."""

from avoidd.supervisor.mission import point_and_go
from avoidd.supervisor.modes import TRANSITIONS, Event, Mode, next_mode
from avoidd.supervisor.supervisor import Decision, Supervisor, SupervisorState

__all__ = ["TRANSITIONS", "Decision", "Event", "Mode", "Supervisor", "SupervisorState", "next_mode", "point_and_go"]
