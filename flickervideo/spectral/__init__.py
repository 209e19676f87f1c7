"""Spectra, colour filters, quantum efficiency and channel weights (the spectral stage).

The renderer calls this stage once per run: spectra x filters x QE -> weight[source, channel],
electrons per second per pixel per unit light level (``docs/design.md``, "Camera equation").

- :data:`WAVELENGTHS_NM`, :func:`integrate`: the common grid 380-780 nm in 1 nm steps and the
  trapezoidal integral over it (:mod:`~flickervideo.spectral.grid`);
- :func:`spectrum`, :func:`luminance_per_unit`, :func:`radiance_per_unit`, :func:`normalise`:
  light SPDs from colour-science names, Planck blackbodies, Ohno (2005) single LEDs or CSV
  files, and their photometry with the CIE 1924 photopic V(lambda), K_m = 683 lm/W
  (:mod:`~flickervideo.spectral.spd`);
- :data:`CHANNEL_KINDS`, :func:`filter_transmittance`, :func:`quantum_efficiency`:
  representative colour-filter and IR-cut curves and a silicon QE, or measured CSV curves
  (:mod:`~flickervideo.spectral.filters`);
The camera equation that turns these curves into electrons is the optics stage's
:func:`~flickervideo.optics.channel_weights`.

Examples
--------
>>> from flickervideo import optics, spectral
>>> red = spectral.normalise(spectral.spectrum({"peak_nm": 625, "fwhm_nm": 20}),
...                          luminance_cd_m2=1000.0)
>>> filters = [spectral.filter_transmittance(k) for k in "RGB"]
>>> w = optics.channel_weights(red[None], filters, spectral.quantum_efficiency(),
...                            pixel_pitch_um=3.0, f_number=2.0)
>>> w.shape
(1, 3)
"""

from .filters import CHANNEL_KINDS, QE_MODELS, filter_transmittance, quantum_efficiency
from .grid import WAVELENGTHS_NM, integrate
from .spd import (
    K_M_LM_W,
    SPECTRUM_FORMS,
    SpectrumSpec,
    luminance_per_unit,
    normalise,
    radiance_per_unit,
    spectrum,
)

__all__ = [
    "CHANNEL_KINDS",
    "K_M_LM_W",
    "QE_MODELS",
    "SPECTRUM_FORMS",
    "WAVELENGTHS_NM",
    "SpectrumSpec",
    "filter_transmittance",
    "integrate",
    "luminance_per_unit",
    "normalise",
    "quantum_efficiency",
    "radiance_per_unit",
    "spectrum",
]
