// Quasi-static field (QSF) and disturbance detectors: each looks at the samples of a recording (causally:
// a decision at sample k uses samples <= k only) and clears its flag on the samples it judges disturbed.
// Running any detector sets ATT_S_QSF_KNOWN on every sample; the flags of several detectors combine with
// AND (a sample is quasi-static only if every detector of that sensor agrees).
#pragma once

#include <attitude/plugin.h>

#include <string>
#include <vector>

namespace attitude {

struct QsfDetector {
  enum Kind {
    kRenaudinAcc,  // window of the last `window` |a|: QSF when the window is full and var(|a|) < threshold
    kRenaudinMag,  // window of the last `window` |m|: QSF when var(|m|) < threshold and ||m_k| - mean| <= outlier
    kMagNorm,      // QSF_mag when ||m| - reference| < threshold
    kAccNorm       // QSF_acc when ||a| - reference| < threshold
  } kind = kMagNorm;
  std::size_t window = 10;  // samples
  double threshold = 15.0;  // (m/s^2)^2 or uT^2 for the variance tests; m/s^2 or uT for the norm gates
  double outlier = 8.0;     // uT (kRenaudinMag)
  double reference = 0.0;   // m/s^2 or uT (norm gates); 0 = the recording's reference (see apply_qsf)
};

// Parses "renaudin-acc", "renaudin-mag", "mag-norm", "acc-norm"; returns false if unknown.
bool parse_qsf_kind(const std::string &name, QsfDetector::Kind &kind);
const char *qsf_kind_name(QsfDetector::Kind kind);

// Sets the QSF flags of `samples`. `mag_reference_norm` (uT) and `gravity` (m/s^2) stand in for a norm
// gate's reference of 0. Samples without the sensor keep their flag cleared for it.
void apply_qsf(std::vector<att_sample> &samples, const std::vector<QsfDetector> &detectors, double mag_reference_norm,
               double gravity);

}  // namespace attitude
