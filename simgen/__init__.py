"""simgen: MuJoCo pedestrian simulation that writes PedRec-format datasets with exact labels."""

__version__ = "0.1.0"
