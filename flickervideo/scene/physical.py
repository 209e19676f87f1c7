"""The physical parts of a scene: its sensor (CFA, curves, ADC, pixels) and its spectra.

Exports :func:`build_sensor` and :func:`spectral_radiance`. The spectral curves come from
:mod:`flickervideo.spectral` (colour-science, loaded only for a physical scene).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..config.keys import Key
from ..config.yaml import Where
from ..errors import InputError, ParameterError
from ..sensor.adc import ADC
from ..sensor.cfa import CFA
from ..sensor.pixel import PixelParams
from .model import Sensor
from .paper import check_exposure_wells
from .spec import SceneFile, SensorSpec

__all__ = ["build_sensor", "spectral_radiance"]


def build_sensor(spec: SceneFile, where: Where, base: Path) -> Sensor:
    """The sensor of a validated scene file with a sensor section; refusals name their key."""
    from ..spectral import filter_transmittance, quantum_efficiency  # heavy: colour-science

    s = spec.sensor
    assert isinstance(s, SensorSpec)
    check_exposure_wells(spec, where)

    def at(*keys: Key) -> list[Key]:
        return ["sensor", *keys]

    try:
        cfa = CFA(s.cfa)
    except ParameterError as exc:
        raise where.error(at("cfa"), str(exc)) from None
    try:
        qe = quantum_efficiency(s.qe, base=base)
    except (ParameterError, InputError) as exc:
        raise where.error(at("qe"), str(exc)) from None
    curves = s.filters.curves()
    for kind in curves:
        if kind not in cfa.kinds:
            raise where.error(
                at("filters", kind),
                f"the CFA {cfa.pattern} has no {kind} sites (its kinds: {', '.join(cfa.kinds)})",
            )
    filters = {}
    for kind in cfa.kinds:
        try:
            filters[kind] = filter_transmittance(kind, curve=curves.get(kind), base=base)
        except (ParameterError, InputError) as exc:
            raise where.error(at("filters", kind), str(exc)) from None
    a = s.adc
    try:
        knees = None if a.companding is None else tuple(tuple(k) for k in a.companding)
        adc = ADC(a.bits, a.gain_e_per_dn, black_level_dn=a.black_level_dn, companding=knees)  # type: ignore[arg-type]
    except ParameterError as exc:
        raise where.error(at("adc"), str(exc)) from None
    # the declaration has checked every value; a pixel the chain still refuses is blamed on the
    # exposure's own full well if it has one, else on the sensor section
    hdr = spec.hdr
    own_wells = [None] if hdr is None else [e.full_well_e for e in hdr.exposures]
    pixels = []
    for i, own in enumerate(own_wells):
        try:
            pixels.append(
                PixelParams(
                    own or s.full_well_e,
                    read_noise_e=s.read_noise_e,
                    dark_current_e_per_s=s.dark_current_e_per_s,
                    temperature_c=s.temperature_c,
                    dark_doubling_c=s.dark_doubling_c,
                    prnu=s.prnu,
                    dsnu_e=s.dsnu_e,
                    row_noise_e=s.row_noise_e,
                    noise=s.noise,
                    adc=adc,
                )
            )
        except ParameterError as exc:
            parts: list[Key] = ["sensor"] if own is None else ["hdr", "exposures", i, "full_well_e"]
            raise where.error(parts, str(exc)) from None
    return Sensor(
        cfa=cfa,
        pixel_pitch_um=s.pixel_pitch_um,
        qe=qe,
        filters=filters,
        pixels=tuple(pixels),
        seed=spec.seed if s.seed is None else s.seed,
    )


def spectral_radiance(entry: Any, parts: list[Key], where: Where, base: Path, needed: bool) -> Any:
    """The entry's spectral radiance at level 1, W/(sr m^2 nm), on the common grid."""
    from ..spectral import normalise, spectrum  # heavy: colour-science

    lum, rad = entry.luminance_cd_m2, entry.radiance_w_sr_m2
    if lum is not None and rad is not None:
        raise where.error(parts, "give luminance_cd_m2 or radiance_w_sr_m2, not both", line=parts)
    if lum is None and rad is None:
        if not needed:
            return None
        raise where.error(
            parts,
            "needs luminance_cd_m2 (or radiance_w_sr_m2): the scene has a sensor section, so its "
            "light needs physical units",
            line=parts,
        )
    try:
        return normalise(
            spectrum(entry.spectrum or "D65", base=base),
            luminance_cd_m2=lum,
            radiance_w_sr_m2=rad,
        )
    except (ParameterError, InputError) as exc:
        raise where.error([*parts, "spectrum"], str(exc)) from None
