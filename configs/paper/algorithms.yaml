# Table III and Fig. 10 of the seed paper: every filter and the phone's own attitude on the recordings
# without magnetic perturbation of the paper's four walking motions (texting, phoning, swinging, back pocket;
# the paper has no front-pocket motion): mean and STD of the quaternion angle difference and of the yaw,
# pitch and roll errors, averaged over the recordings; the same per phone model (the paper reports a study
# on a Nexus 5); QAD over time for the texting recordings.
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
    motions: [texting, phoning, swinging, backpocket]
sinks:
  - {type: metrics, metrics: [paper], out: table3}
  - {type: metrics, metrics: [paper], group_by: device, out: table3-by-device}
  - {type: series, recordings: ["*_NoDist_Texting"], every: 4}
  - {type: report}   # results/<experiment>/report.html: the tables as charts, with the series plotted
