"""Scoring, statistics, the declared analysis plan, the claims and the figures."""
