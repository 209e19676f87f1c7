# The seed paper's validation study (its Table 2) as a campaign: PWM lights at 70, 89, 241 and
# 415 Hz x duty cycles 10, 50 and 90 % x exposures 5 ms (no LED flicker mitigation) and 11 ms
# (LFM); RC edges, HLC 0.001; L = 0.25 + 0.5 w (off 0.25 au, on 0.75 au); phase 0; 30 fps,
# 300 frames; FDI threshold and MMP delta 10 %. The scene is one lamp seen by the paper's pixel
# through a global shutter (every row the study's one pixel), its ROI inside the lamp: the fast
# path (the batched engine) computes it. The axes are listed as the study loops (exposure, duty
# cycle, frequency), so config_id follows its rows: fmi, fdi_x_dark (FDI against the light's
# off level) and the series are `flickervideo study p2020`'s results.csv, number for number.
name: p2020
scene:
  name: p2020_lamp
  camera: {width: 8, height: 8, fps: 30, frames: 300, exposure_ms: 5, start_ms: 0,
           line_time_us: 0}
  sensor: {model: paper}
  lights:
    - name: led
      rect: [0, 0, 8, 8]
      source: {kind: pwm, frequency_hz: 70, duty_cycle: 0.1, edge: rc, hlc: 0.001, offset: 0.25,
               contrast: 0.5, phase_deg: 0}
  rois: [{name: led, x: 2, y: 2, width: 4, height: 4, light: led}]
  measure: {threshold: 0.1, delta: 0.1}
axes:
  camera.exposure_ms: [5, 11]
  lights[name=led].source.duty_cycle: [0.1, 0.5, 0.9]
  lights[name=led].source.frequency_hz: [70, 89, 241, 415]
metrics: [fmi, fdi, mmp, saturated]
