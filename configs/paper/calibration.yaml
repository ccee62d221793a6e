# Table VI of the seed paper: the filters on uncalibrated data, on the OS-calibrated streams, with our own
# magnetometer calibration (Renaudin / ellipsoid), with our own magnetometer and accelerometer calibration
# (Frosio), and with our own calibration of all three sensors; one input per calibration, compared per input,
# on the recordings of Table III (no magnetic perturbation; texting, phoning, swinging, back pocket).
base: common.yaml
experiment: paper-calibration
description: Table VI - the effect of calibration.
inputs:
  - name: uncalibrated
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: raw
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, backpocket]
  - name: os-calibrated
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: os-else-raw
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, backpocket]
  - name: own-mag
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: {accelerometer: raw, gyroscope: raw, magnetometer: own}
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, backpocket]
  - name: own-mag-acc
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: {accelerometer: own, gyroscope: raw, magnetometer: own}
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, backpocket]
  - name: own-all
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: own
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, backpocket]
sinks:
  - {type: metrics, metrics: [qad_mean, qad_std, yaw_mean, pitch_mean, roll_mean], group_by: input, out: table6}
  - {type: report}   # results/<experiment>/report.html: the tables as charts, with the series plotted
