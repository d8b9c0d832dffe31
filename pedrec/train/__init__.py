"""Training PedRecNet: typed config, data mixing, optimiser and schedules, checkpoints/resume, DDP, protocol.

Modules import torch; keep them out of pedrec's torch-free core. See docs/training.md.
"""
