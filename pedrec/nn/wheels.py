"""Weight files that ship inside installed PyPI packages (wheels): found on disk, never downloaded.

A :class:`WheelFile` names a distribution, its version pin and a path inside it. :func:`locate` finds the file
through the distribution's installed file list (``importlib.metadata``), without importing the package: mediapipe,
for one, only installs cleanly here with ``--no-deps`` and would not import. A missing package or file is one
:class:`pedrec.errors.InputError` line naming what to install.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from pedrec.errors import InputError


@dataclass(frozen=True)
class WheelFile:
    """A file inside a PyPI distribution, with where it comes from and under which licence."""

    distribution: str  # the PyPI name, e.g. "mediapipe"
    version: str | None  # the pin the file was checked with ("0.10.14"); None: any version
    path: str  # inside site-packages, e.g. "mediapipe/modules/pose_landmark/pose_landmark_full.tflite"
    licence: str
    install: str  # the pip command that brings it

    @property
    def requirement(self) -> str:
        return f"{self.distribution}=={self.version}" if self.version else self.distribution


def locate(wheel: WheelFile, what: str) -> Path:
    """The local path of a wheel's file; InputError naming the package to install when it is not there.

    `what` names the file's use in the message (e.g. "model.pretrained: blazepose").
    """
    try:
        dist = metadata.distribution(wheel.distribution)
    except metadata.PackageNotFoundError:
        raise InputError(f"{what}: the weights ship in the PyPI package {wheel.requirement}, which is not installed; "
                         f"install it with `{wheel.install}`") from None
    if wheel.version and dist.version != wheel.version:
        raise InputError(f"{what}: {wheel.distribution} {dist.version} is installed, but the weights are read from "
                         f"{wheel.requirement} (newer releases ship no such file); `{wheel.install}`")
    for f in dist.files or ():
        if str(f).replace("\\", "/") == wheel.path:
            path = Path(str(dist.locate_file(f)))
            if path.is_file():
                return path
            break
    raise InputError(f"{what}: {wheel.requirement} is installed but its file {wheel.path} is missing; reinstall it "
                     f"with `{wheel.install} --force-reinstall`")
