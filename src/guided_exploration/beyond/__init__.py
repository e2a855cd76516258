"""Past the paper: adaptive test-time exploration, priors without annotators, ablations."""
