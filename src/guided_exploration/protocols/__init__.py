"""The protocols: :mod:`.base` holds a protocol's configuration, the registry of kinds and
what every stage shares; each kind is a package that registers itself, :mod:`.budget`
(Exp 2, time budgets and preconditions) and :mod:`.count` (Exp 1, N distinct behaviors),
with one module per stage (contexts, surrogate, policies, evaluate, report) whose ``run``
the stage script calls. Beside them: the fidelity modes, the seeded splits, the classifier
study and the controls with a known answer. A new kind is a new package here plus its config."""

from guided_exploration.protocols import budget, count
from guided_exploration.protocols.base import KINDS, TRIAL, Protocol, kind_of, load, protocol_config, read_tables

__all__ = ["KINDS", "TRIAL", "Protocol", "budget", "count", "kind_of", "load", "protocol_config", "read_tables"]
