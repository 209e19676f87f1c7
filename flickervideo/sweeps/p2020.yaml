# The seed paper's validation study (its Table 2) as a sweep: PWM lights at 70, 89, 241 and
# 415 Hz x duty cycles 10, 50 and 90 % x exposures 5 ms (no LED flicker mitigation) and 11 ms
# (LFM); RC edges, HLC 0.001; L = 0.25 + 0.5 w (off 0.25 au, on 0.75 au); phase 0; 30 fps,
# 300 frames; FDI threshold and MMP delta 10 %. The axes are listed as the study loops (exposure,
# duty cycle, frequency), so config_id follows its rows; with the phase-averaged columns this is
# `flickervideo study p2020`'s results.csv, number for number.
name: p2020
light: {kind: pwm, frequency_hz: 70, duty_cycle: 0.1, edge: rc, hlc: 0.001, offset: 0.25,
        contrast: 0.5, phase_deg: 0}
camera: {fps: 30, frames: 300, exposure_ms: 5, start_ms: 0}
axes:
  camera.exposure_ms: [5, 11]
  light.duty_cycle: [0.1, 0.5, 0.9]
  light.frequency_hz: [70, 89, 241, 415]
metrics: [fmi, fdi, mmp, saturated]
measure: {threshold: 0.1, delta: 0.1}
phase_averaged: true
