"""What every step shares: errors, atomic I/O, the registry, seeding, workers, progress, plotting, Cohen's kappa."""
