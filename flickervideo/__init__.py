"""flickervideo: exact rolling-shutter videos of PWM and AC lights, and P2020 flicker metrics.

The package synthesizes what a rolling-shutter camera records of LED and AC lights, exactly,
and measures the IEEE P2020 flicker metrics on it. Its folders are the pipeline's stages, in
the order data flows through them:

:mod:`~flickervideo.config` (the file machinery: YAML, value types, key paths, JSON Schemas),
:mod:`~flickervideo.light` (light models with exact integrals), :mod:`~flickervideo.timing`
(exposure windows) and :mod:`~flickervideo.geometry` (shapes), :mod:`~flickervideo.spectral`
(spectra, filters, QE), :mod:`~flickervideo.optics` (coverage, blur, camera equation),
:mod:`~flickervideo.sensor` (pixel chain, CFA), :mod:`~flickervideo.isp` (merge, demosaic,
tone map, display encoding), :mod:`~flickervideo.metrics` (FMI, FDI, MMP and their
references), :mod:`~flickervideo.io` (readers and writers), :mod:`~flickervideo.scene` (scene
files), :mod:`~flickervideo.measure` (metrics on ROIs of any video),
:mod:`~flickervideo.render` (the orchestrator), :mod:`~flickervideo.sweep` (metrics over
grids and samples of configurations, no image), :mod:`~flickervideo.study` (the seed paper's
validation study), :mod:`~flickervideo.dataset` (renders over grids and samples of scene
edits), :mod:`~flickervideo.report` (figures and pages) and :mod:`~flickervideo.cli`. Every
subpackage loads on first use, so ``import flickervideo`` is quick.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
