"""Class registries selectable by name from the config (estimators, protocol kinds)."""

from __future__ import annotations

from collections.abc import Callable


def registering(table: dict[str, type], attribute: str, what: str) -> Callable[[str], Callable[[type], type]]:
    """A class decorator factory: ``@register(name)`` puts the class in ``table`` under
    ``name`` and sets its ``attribute`` to ``name``; a name registered twice is an error."""

    def register(name: str) -> Callable[[type], type]:
        def add(cls: type) -> type:
            if name in table:
                raise ValueError(f"{what} {name!r} is already registered")
            setattr(cls, attribute, name)
            table[name] = cls
            return cls

        return add

    return register
