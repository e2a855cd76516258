"""Data made up, seeded: raw recordings for the synthetic profile (:mod:`.recordings`),
feature-level Exp 2 datasets of any size for the controls and the cost curve
(:mod:`.features`), and the example robot's folder of the walkthrough (:mod:`.example`).
Each writes or returns what the readers of :mod:`guided_exploration.datasets` take."""
