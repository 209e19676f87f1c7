# The seed paper's HDR pixel on one PWM patch: the camera of sweeps/hdr_merge.yaml, rendered.
#
# sensor: {model: paper} is the pixel of the seed paper (Wittpahl, Braun, Deegan, "Photo-diode
# model") that a sweep's pixel: declares: the signal is the light's integral over each row's
# exposure (level x ms) times coverage, times a sensitivity, with shot and read noise counted in
# electrons, clipped at a full well in au. Two staggered exposures (11 ms and 0.6875 ms) are
# merged by the alpha blend between 80 % and 95 % of the long exposure's full well. The lamp
# (197 Hz PWM, 20 % duty, level 5 when on) puts 11 au into the long exposure and saturates its
# 4 au well, so the merge takes it from the short exposure, which misses pulses: the video
# flickers fully (FMI 1), where the long exposure alone, which holds two or three pulses,
# would give an FMI of about 0.17. This is one point of the hdr_merge sweep's map
# (exposures[1].exposure_ms 0.6875, frequency 197 Hz, a global shutter like the sweep's one
# pixel): the lamp ROI's exact series in groundtruth.csv is the sweep's series of that point.
#
# FDI takes X_ref,off from the dim background around the lamp.
name: paper_hdr
seed: 2
camera:
  width: 64
  height: 48
  fps: 30
  frames: 60
  line_time_us: 0            # a global shutter: every row is the sweep's one pixel
sensor:
  model: paper
  sensitivity: 1.0
  full_well_au: 4.0          # au after sensitivity: the lamp's 11 au saturates the long exposure
  noise: {electrons_per_au: 100, read_noise_e: 2.0}
hdr:
  timing: sequential
  exposures:
    - {exposure_ms: 11}
    - {exposure_ms: 0.6875}    # 0.6875 ms x level 5 = 3.4 au: never clips at 4 au
  merge: {start: 0.8, end: 0.95}
background:
  level: 0.05
lights:
  - name: lamp
    rect: [16, 12, 32, 24]
    source: {kind: pwm, frequency_hz: 197, duty_cycle: 0.2, edge: rc, hlc: 0.002, offset: 0.0, contrast: 5.0}
measure:
  reference_off_roi: background
output:
  formats: [exr, mp4]
