# The HDR merge artefact of scenes/headlamp_hdr.yaml as a map: a bright PWM headlamp (duty 20 %,
# RC edges) seen by a staggered two-exposure paper pixel (scenes/paper_hdr.yaml without its
# noise and background), the long exposure 11 ms and the short one 11 ms / ratio. The lamp
# saturates the long exposure, so the merge takes it from the short one, which misses pulses
# when it is shorter than the dark part of the period: FDI falls and FMI rises below ratio
# ~ 1 / (1 - duty) x (frequency x 11 ms), across frequency x exposure ratio. The fast path.
name: hdr_merge
scene:
  name: hdr_lamp
  camera: {width: 8, height: 8, fps: 30, frames: 300, line_time_us: 0}
  sensor:
    model: paper
    sensitivity: 1.0
    full_well_au: 4.0        # au: the lamp's 11 ms x 0.2 x level 5 = 11 au saturates it
  hdr:
    timing: sequential
    exposures:
      - {exposure_ms: 11}
      - {exposure_ms: 0.6875}
    merge: {start: 0.8, end: 0.95}
  lights:
    - name: lamp
      rect: [0, 0, 8, 8]
      source: {kind: pwm, frequency_hz: 197, duty_cycle: 0.2, edge: rc, hlc: 0.002, offset: 0.0,
               contrast: 5.0}
  rois: [{name: lamp, x: 2, y: 2, width: 4, height: 4, light: lamp}]
axes:
  hdr.exposures[1].exposure_ms: {logspace: [0.02, 11, 40]}
  lights[name=lamp].source.frequency_hz: {logspace: [60, 2000, 60]}
metrics: [fmi, fdi, mmp, saturated]
