"""The plan of a render: what is computed once per run, before the first frame.

Exports :class:`Layer`, :class:`RenderPlan` and :func:`plan_render`. The plan holds every
source's weight over its own bounding box (exact coverage in painter's order, the optional lens
blur: :func:`~flickervideo.optics.layer_weights`), the background's weight times its image, and
the imaging of the frames (:mod:`~flickervideo.render.imaging`): the paper's arbitrary unit (as
it is, or through the paper's pixel: :mod:`~flickervideo.render.paper`), or a physical sensor
whose channel weights are folded into the layers so that compositing the row integrals gives
mean photo-electrons.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..light.base import Light
from ..optics import layer_weights
from ..scene.model import Scene
from .imaging import AuImaging, Imaging, physical_imaging
from .paper import PaperImaging

__all__ = ["Layer", "RenderPlan", "plan_render"]


@dataclass(frozen=True)
class Layer:
    """One source's weight over its box: rows [r0, r1), cols [c0, c1)."""

    name: str
    light: Light
    r0: int
    c0: int
    data: npt.NDArray[np.float32]

    @property
    def r1(self) -> int:
        """One past the last row."""
        return self.r0 + self.data.shape[0]

    @property
    def c1(self) -> int:
        """One past the last column."""
        return self.c0 + self.data.shape[1]


@dataclass(frozen=True)
class RenderPlan:
    """What a render computes once: the sources, their weights and the imaging of the frames.

    ``sources`` lists the background first, then the lights that show (``names`` the same:
    ``background`` and the lights' names). ``background`` is the (H, W) weight of the
    background times its image; in physical mode every weight already carries the channel
    weight of each pixel's CFA site (electrons per au: e-/s per unit level x 1e-3).
    """

    scene: Scene
    sources: tuple[Light, ...]
    names: tuple[str, ...]
    background: npt.NDArray[np.float32]
    layers: tuple[Layer, ...]
    imaging: Imaging

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of a frame."""
        return self.scene.camera.height, self.scene.camera.width


def plan_render(scene: Scene) -> RenderPlan:
    """Compute the per-run part of a render: coverage weights of the background and lights."""
    cam = scene.camera
    layers = layer_weights(
        [lp.shape for lp in scene.lights],
        height=cam.height,
        width=cam.width,
        blur_sigma_px=scene.optics.blur_sigma_px,
        background=scene.background.image,
    )
    kept: list[Layer] = []
    for lp, patch in zip(scene.lights, layers.patches, strict=True):
        data = np.asarray(patch.data, dtype=np.float32)
        if data.size == 0 or not np.any(data):
            continue  # hidden by later lights or outside the frame
        kept.append(Layer(lp.name, lp.source, int(patch.row0), int(patch.col0), data))
    bg = np.ascontiguousarray(layers.background, dtype=np.float32)
    names = ("background", *(layer.name for layer in kept))
    sources = (scene.background.light, *(layer.light for layer in kept))
    if scene.sensor is None:
        # the paper's pixel images the au path's frames, coverage and row integrals as they are
        imaging: Imaging = AuImaging(scene) if scene.paper is None else PaperImaging(scene)
        return RenderPlan(scene, sources, names, bg, tuple(kept), imaging)
    physical = physical_imaging(scene, names)
    per_au = physical.weights * 1e-3  # the row integrals are in au = level x ms
    index = physical.cfa.index_map(cam.height, cam.width)
    bg = (bg * per_au[0][index]).astype(np.float32)
    folded = tuple(
        Layer(
            layer.name,
            layer.light,
            layer.r0,
            layer.c0,
            (layer.data * per_au[s][index[layer.r0 : layer.r1, layer.c0 : layer.c1]]).astype(
                np.float32
            ),
        )
        for s, layer in enumerate(kept, start=1)
    )
    return RenderPlan(scene, sources, names, bg, folded, physical)
