# LED flicker mitigation on the physical camera: the split-pixel sensor of
# scenes/lfm_split_pixel.yaml (RCCB, shot, read, dark and row noise, PRNU, a 12-bit ADC; the
# large and small photodiodes integrate 11 ms at once) over the headlamp's PWM frequency
# 90-600 Hz x duty cycle 10-50 %, 30 frames each: 20 x 10 = 200 configurations. Every
# configuration is rendered and measured (the per-configuration path: a physical sensor, a
# background, a round lamp), each ROI per CFA plane; the maps show where the merged lamp still
# flickers.
name: lfm_physical
scene: lfm_split_pixel
frames: 30
axes:
  lights[name=headlamp].source.frequency_hz: {linspace: [90, 600, 20]}
  lights[name=headlamp].source.duty_cycle: {linspace: [0.1, 0.5, 10]}
metrics: [fmi, fdi, mmp, saturated]
