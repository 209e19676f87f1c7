# The P2020 chart's LED patch (flickervideo/scenes/p2020_chart.yaml) as a training set: one
# RC-edged PWM LED at the chart's levels (off 0.25, on 0.75), beside the chart's off and DC on
# reference patches, at 160x120 and 30 fps for 1 s, over 4 frequencies x 2 duty cycles x
# 4 exposures x rolling or global shutter = 64 short clips (MP4, and the exact ground truth of
# each ROI in the index). The references are the patches (measure.reference_off_roi and
# reference_on_roi), so FDI and MMP need no reference stretch of the video.
name: led_patch
scene:
  name: led_patch
  seed: 0
  camera:
    width: 160
    height: 120
    fps: 30
    frames: 30
    exposure_ms: 5
    vblank_rows: 45        # rolling shutter: line time 1 / (30 * 165) s = 202 us
  background: {level: 0.05}
  measure:
    reference_off_roi: off_reference
    reference_on_roi: dc_on_reference
  output: {formats: [mp4]}
  lights:
    - name: led
      rect: [8, 10, 84, 100]
      source: {kind: pwm, frequency_hz: 145, duty_cycle: 0.25, edge: rc, hlc: 0.001,
               offset: 0.25, contrast: 0.5}
    - name: off_reference
      rect: [104, 10, 48, 45]
      source: {kind: constant, level: 0.25}
    - name: dc_on_reference
      rect: [104, 65, 48, 45]
      source: {kind: constant, level: 0.75}
formats: [mp4]
chunk_size: 4
axes:
  lights[name=led].source.frequency_hz: [90.5, 145, 301, 1003]
  lights[name=led].source.duty_cycle: [0.1, 0.5]
  camera.exposure_ms: [1, 2.5, 5, 11]
  camera.line_time_us: [202.02, 0]   # rolling (the chart's readout), global
