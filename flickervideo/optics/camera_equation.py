"""Channel weights: electrons per second per pixel per unit light level, by the camera equation.

Exports :func:`channel_weights`, the once-per-run table weight[source, channel] of the renderer
(``docs/design.md``, "Camera equation": spectra x CFA x QE -> weight[source, channel kind]).

Model
-----
The camera equation for an on-axis point of a distant object (object distance much larger than
the focal length, no vignetting) gives the sensor-plane spectral irradiance of a scene spectral
radiance L(lambda):

    E(lambda) = pi * L(lambda) * T / (4 N^2)            [W/(m^2 nm)]

with N the f-number and T the lens transmittance. Dividing by the photon energy h c / lambda
gives the photon flux per area and per nm; a pixel of pitch p (area p^2) with quantum
efficiency QE(lambda) behind a filter of transmittance F_k(lambda) collects

    w[s, k] = p^2 * integral( E_s(lambda) * lambda / (h c) * QE(lambda) * F_k(lambda) dlambda )

electrons per second, with the integral trapezoidal on
:data:`~flickervideo.spectral.WAVELENGTHS_NM`. Fill factor and microlens gain are folded into
QE (QE is per pixel area, p^2); h = 6.62607015e-34 J s and c = 299792458 m/s are exact (SI 2019).

With N the working f-number defined from the image-side numerical aperture, N = 1 / (2 NA),
pi / (4 N^2) = pi NA^2 is exact for an aplanatic lens; with the nominal f-number it is the
distant-object approximation (magnification << 1).

References
----------
The camera equation (image irradiance of a Lambertian scene radiance), e.g. B. Jähne,
*Digital Image Processing*, Springer, chapter "Radiometry of imaging"; the photon and electron
bookkeeping (photons = E A t lambda / (h c), electrons = QE x photons) as in EMVA Standard 1288.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .._checks import check_interval, check_positive
from ..errors import ParameterError
from ..spectral.grid import _WEIGHTS_NM, WAVELENGTHS_NM, FloatArray

__all__ = ["channel_weights"]

_H_J_S = 6.62607015e-34
_C_M_S = 299792458.0


def channel_weights(
    spds: npt.ArrayLike,
    filters: npt.ArrayLike,
    qe: npt.ArrayLike,
    *,
    pixel_pitch_um: float,
    f_number: float,
    transmittance: float = 1.0,
) -> FloatArray:
    """Electrons per second per pixel per unit light level, for each source and channel.

    Parameters
    ----------
    spds : (S, N) array_like, W/(sr m^2 nm)
        Spectral radiance of each source at light level 1, on the grid; finite, >= 0. Any
        leading shape (..., N) is allowed.
    filters : (K, N) array_like
        Transmittance of each channel's filter stack, in [0, 1].
    qe : (N,) array_like
        Quantum efficiency, electrons per photon, in [0, 1].
    pixel_pitch_um : float, um
        Pixel pitch, > 0; the pixel area is its square.
    f_number : float
        Working f-number N of the lens, > 0.
    transmittance : float
        Lens transmittance T, in (0, 1].

    Returns
    -------
    (S, K) ndarray, electrons/s per unit light level
        The weights (shape (..., K) for spds of shape (..., N)).

    Examples
    --------
    A flat spectrum of 0.01 W/(sr m^2 nm) seen at f/2 by a 3 um pixel with QE 0.5:

    >>> n = WAVELENGTHS_NM.size
    >>> w = channel_weights(np.full((1, n), 0.01), np.ones((1, n)), np.full(n, 0.5),
    ...                     pixel_pitch_um=3.0, f_number=2.0)
    >>> w.shape, round(float(w[0, 0]) / 1e6, 3)
    ((1, 1), 10.319)
    """
    n = WAVELENGTHS_NM.size
    s = _array("spds", spds)
    f = _array("filters", filters)
    q = _array("qe", qe)
    if s.ndim < 1 or s.shape[-1] != n:
        raise ParameterError(f"spds must have shape (S, {n}) (the grid), got {s.shape}")
    if f.ndim != 2 or f.shape[-1] != n:
        raise ParameterError(f"filters must have shape (K, {n}) (the grid), got {f.shape}")
    if q.shape != (n,):
        raise ParameterError(f"qe must have shape ({n},) (the grid), got {q.shape}")
    _bounded("spds", s, upper=None)
    _bounded("filters", f, upper=1.0)
    _bounded("qe", q, upper=1.0)
    pitch_m = check_positive("pixel_pitch_um", pixel_pitch_um) * 1e-6
    n_f = check_positive("f_number", f_number)
    t = check_interval("transmittance", transmittance, 0.0, 1.0, closed_high=True)
    # photons per joule at each wavelength (nm -> m), times the trapezoid weights (nm)
    photons_per_j = WAVELENGTHS_NM * 1e-9 / (_H_J_S * _C_M_S)
    kernel = f * (q * photons_per_j * _WEIGHTS_NM)  # (K, N), electrons/J * nm
    gain = math.pi * t / (4.0 * n_f**2) * pitch_m**2  # sr * m^2: radiance -> power on the pixel
    return np.asarray(gain * (s @ kernel.T), dtype=np.float64)


def _array(name: str, values: npt.ArrayLike) -> FloatArray:
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an array of numbers, got {values!r}") from None


def _bounded(name: str, arr: FloatArray, *, upper: float | None) -> None:
    bad = ~np.isfinite(arr) | (arr < 0)
    if upper is not None:
        bad |= arr > upper
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        allowed = ">= 0" if upper is None else f"in [0, {upper:g}]"
        raise ParameterError(
            f"{name} must be finite and {allowed}, got {float(arr[idx])!r} at index {idx} "
            f"({WAVELENGTHS_NM[idx[-1]]:g} nm)"
        )
