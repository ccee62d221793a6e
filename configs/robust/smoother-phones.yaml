# robust-smoother (plugins/smoother) at its defaults against robust on the phones (configs/tyrex/benchmark.yaml's
# input: the development set when unpacked, 100 Hz, own calibration), mean QAD per recording and per group of
# the manifest. Its rows are in the *-offline tables. Goal of issue 13 part 7: mean QAD under 3.5 deg.
#
#   attitude run configs/robust/smoother-phones.yaml
base: ../tyrex/benchmark.yaml
experiment: smoother-phones
description: robust-smoother (offline) at its defaults, with robust, on the phones.
filters:
  - robust
  - robust-smoother
sinks:
  - {type: metrics, metrics: [qad_mean], out: scores}
  - {type: metrics, metrics: [qad_mean], out: user, group_by: user, print: false}
  - {type: metrics, metrics: [qad_mean], out: device, group_by: device, print: false}
  - {type: metrics, metrics: [qad_mean], out: perturbation, group_by: mag_perturbation, print: false}
  - {type: metrics, metrics: [qad_mean], out: motion, group_by: motion, print: false}
