# Table III and Fig. 10 of the seed paper: every filter and the phone's own attitude on the recordings
# without magnetic perturbation (texting, phoning, swinging, pocket): mean and STD of the quaternion angle
# difference and of the yaw, pitch and roll errors, averaged over the recordings; QAD over time for the
# texting recording.
base: common.yaml
experiment: paper-algorithms
description: Table III - the filters compared on the recordings without magnetic perturbation.
inputs:
  - name: smartphones
    type: tyrex
    root: ${TYREX_ROOT}
    wmm: ${DATASETS}/wmm
    rate_hz: 200
    alignment: extrapolate-mag
    calibration: own
    mag_perturbation: [0]
    motions: [texting, phoning, swinging, frontpocket, backpocket]
sinks:
  - {type: metrics, metrics: [paper], out: table3}
  - {type: series, recordings: ["*_NoDist_Texting"], every: 4}
