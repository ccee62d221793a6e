# Table IV of the seed paper: the same comparison per motion (mean over the recordings of each motion), with
# the mean and STD of QAD, yaw, pitch and roll as the paper's table; every motion without magnetic perturbation.
base: common.yaml
experiment: paper-motions
description: Table IV - the filters per motion.
sinks:
  - {type: metrics, metrics: [paper], group_by: motion, out: table4}
  - {type: report}   # results/<experiment>/report.html: the tables as charts, with the series plotted
