"""Guided Exploration: which exploratory behaviors should a robot spend its time on
to learn a new word (Thomason, Sinapov, Mooney & Stone, AAAI-18)."""

__version__ = "0.1.0"
