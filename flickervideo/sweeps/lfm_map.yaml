# Where an exposure mitigates LED flicker: a dense map of RC-edged PWM lights (the paper's
# levels, 0.25 + 0.5 w) over frequency 50-2000 Hz x duty cycle 5-95 % x exposure 1-20 ms x four
# light phases, 30 fps, 300 frames. An exposure that covers a whole number of periods sees no
# flicker (FMI near 0, MMP near 1); the heat maps show those ridges and where they run out.
# 120 x 19 x 20 x 4 = 182400 configurations of one lamp through the paper's pixel (a global
# shutter, the ROI inside the lamp): the fast path, about a minute on two cores.
name: lfm_map
scene:
  name: lfm_lamp
  camera: {width: 8, height: 8, fps: 30, frames: 300, exposure_ms: 11, line_time_us: 0}
  sensor: {model: paper}
  lights:
    - name: led
      rect: [0, 0, 8, 8]
      source: {kind: pwm, frequency_hz: 90, duty_cycle: 0.5, edge: rc, hlc: 0.001, offset: 0.25,
               contrast: 0.5}
  rois: [{name: led, x: 2, y: 2, width: 4, height: 4, light: led}]
axes:
  lights[name=led].source.frequency_hz: {logspace: [50, 2000, 120]}
  lights[name=led].source.duty_cycle: {linspace: [0.05, 0.95, 19]}
  camera.exposure_ms: {linspace: [1, 20, 20]}
  lights[name=led].source.phase_deg: [0, 90, 180, 270]
metrics: [fmi, fdi, mmp, saturated]
