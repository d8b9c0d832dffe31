"""Parametric MuJoCo humanoids: body parameters, joint table, MJCF builder, appearance, body/head frames."""
