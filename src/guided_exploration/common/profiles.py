"""Run profiles: a config section's ``profiles.<name>`` overrides (``-S profile=quick``),
applied the same way to a protocol, a fit set and the controls."""

from __future__ import annotations

DEFAULT = "paper"


def with_profile(section: dict, profile: str | None) -> dict:
    """``section`` without its ``profiles`` key, with the keys of ``profiles.<profile>``
    (default ``paper``) put over its own; the section itself is left as it is."""
    config = dict(section)
    overrides = (config.pop("profiles", None) or {}).get(profile or DEFAULT)
    return config | (overrides or {})
