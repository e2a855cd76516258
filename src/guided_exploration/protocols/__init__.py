"""The protocol engine (README "Protocols"): :mod:`.base` holds the interface the stages
call and the registry of kinds; each kind is one module that registers itself:
:mod:`.budget` (Exp 2, time budgets and preconditions) and :mod:`.count` (Exp 1, N
distinct behaviors). A new kind is a new module here plus its config."""

from guided_exploration.protocols import budget, count
from guided_exploration.protocols.base import KINDS, TRIAL, Protocol, kind_of, load, protocol_config, read_tables

__all__ = ["KINDS", "TRIAL", "Protocol", "budget", "count", "kind_of", "load", "protocol_config", "read_tables"]
