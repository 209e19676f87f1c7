"""The shipped sweeps as they were in the old sweep form (light:, camera:, pixel:).

Before they became campaign files (flickervideo/sweeps/*.yaml), the shipped sweeps were these
engine inputs; the tests run them through the engine directly, which the fast path of the
campaigns must match (tests/test_sweep_campaign.py), and test the engine on them
(tests/test_sweep.py).
"""

from __future__ import annotations

_LAMP = {"kind": "pwm", "edge": "rc", "hlc": 0.001, "offset": 0.25, "contrast": 0.5}
#: The old files' content by name (their ``metrics`` and ``measure`` were the defaults but
#: for hdr_merge's references).
OLD = {
    "p2020": {
        "light": dict(_LAMP, frequency_hz=70, duty_cycle=0.1, phase_deg=0),
        "camera": {"fps": 30, "frames": 300, "exposure_ms": 5, "start_ms": 0},
        "axes": {"camera.exposure_ms": [5, 11], "light.duty_cycle": [0.1, 0.5, 0.9],
                 "light.frequency_hz": [70, 89, 241, 415]},
    },
    "lfm_map": {
        "light": dict(_LAMP, frequency_hz=90, duty_cycle=0.5),
        "camera": {"fps": 30, "frames": 300, "exposure_ms": 11},
        "axes": {"light.frequency_hz": {"logspace": [50, 2000, 120]},
                 "light.duty_cycle": {"linspace": [0.05, 0.95, 19]},
                 "camera.exposure_ms": {"linspace": [1, 20, 20]},
                 "light.phase_deg": [0, 90, 180, 270]},
    },
    "hdr_merge": {
        "light": {"kind": "pwm", "frequency_hz": 197, "duty_cycle": 0.2, "edge": "rc",
                  "hlc": 0.002, "offset": 0.0, "contrast": 5.0},
        "camera": {"fps": 30, "frames": 300},
        "pixel": {"sensitivity": 1.0, "full_well": 4.0, "hdr": {
            "timing": "sequential", "exposures": [{"exposure_ms": 11}, {"exposure_ms": 0.6875}],
            "merge": {"start": 0.8, "end": 0.95}}},
        "axes": {"pixel.hdr.exposures[1].exposure_ms": {"logspace": [0.02, 11, 40]},
                 "light.frequency_hz": {"logspace": [60, 2000, 60]}},
        "measure": {"references": ["dc_equivalent", "segment_mean"]},
    },
}  # fmt: skip
