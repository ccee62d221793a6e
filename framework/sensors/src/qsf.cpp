#include <attitude/sensors/qsf.hpp>

#include <cmath>
#include <deque>

namespace attitude {
namespace {

double norm(const att_vec3 &v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// Variance (N - 1, as MATLAB's var) and mean of a window; 0 variance for fewer than two values.
void stats(const std::deque<double> &w, double &mean, double &var) {
  mean = 0;
  for (double x : w) mean += x;
  mean /= static_cast<double>(w.size());
  var = 0;
  for (double x : w) var += (x - mean) * (x - mean);
  var = w.size() > 1 ? var / static_cast<double>(w.size() - 1) : 0.0;
}

}  // namespace

bool parse_qsf_kind(const std::string &name, QsfDetector::Kind &kind) {
  if (name == "renaudin-acc") kind = QsfDetector::kRenaudinAcc;
  else if (name == "renaudin-mag") kind = QsfDetector::kRenaudinMag;
  else if (name == "mag-norm") kind = QsfDetector::kMagNorm;
  else if (name == "acc-norm") kind = QsfDetector::kAccNorm;
  else return false;
  return true;
}

const char *qsf_kind_name(QsfDetector::Kind kind) {
  switch (kind) {
    case QsfDetector::kRenaudinAcc: return "renaudin-acc";
    case QsfDetector::kRenaudinMag: return "renaudin-mag";
    case QsfDetector::kMagNorm: return "mag-norm";
    case QsfDetector::kAccNorm: return "acc-norm";
  }
  return "?";
}

void apply_qsf(std::vector<att_sample> &samples, const std::vector<QsfDetector> &detectors, double mag_reference_norm,
               double gravity) {
  if (detectors.empty()) return;
  // Start from "quasi-static" for every sensor present; each detector may only clear.
  for (att_sample &s : samples) {
    s.valid |= ATT_S_QSF_KNOWN;
    s.valid &= ~static_cast<uint32_t>(ATT_S_QSF_ACC | ATT_S_QSF_MAG);
    if (s.valid & ATT_S_ACCEL) s.valid |= ATT_S_QSF_ACC;
    if (s.valid & ATT_S_MAG) s.valid |= ATT_S_QSF_MAG;
  }
  for (const QsfDetector &d : detectors) {
    const bool acc = d.kind == QsfDetector::kRenaudinAcc || d.kind == QsfDetector::kAccNorm;
    const uint32_t sensor = acc ? uint32_t{ATT_S_ACCEL} : uint32_t{ATT_S_MAG};
    const uint32_t flag = acc ? uint32_t{ATT_S_QSF_ACC} : uint32_t{ATT_S_QSF_MAG};
    const double ref = d.reference > 0 ? d.reference : (acc ? gravity : mag_reference_norm);
    std::deque<double> window;
    for (att_sample &s : samples) {
      if (!(s.valid & sensor)) continue;
      const double n = norm(acc ? s.accel : s.mag);
      bool qsf = std::isfinite(n);
      switch (d.kind) {
        case QsfDetector::kRenaudinAcc:
        case QsfDetector::kRenaudinMag: {
          window.push_back(n);
          if (window.size() > d.window) window.pop_front();
          double mean = 0, var = 0;
          stats(window, mean, var);
          if (d.kind == QsfDetector::kRenaudinAcc) qsf = qsf && window.size() == d.window && var < d.threshold;
          else qsf = qsf && var < d.threshold && std::fabs(n - mean) <= d.outlier;
          break;
        }
        case QsfDetector::kMagNorm:
        case QsfDetector::kAccNorm:
          qsf = qsf && std::fabs(n - ref) < d.threshold;
          break;
      }
      if (!qsf) s.valid &= ~flag;
    }
  }
}

}  // namespace attitude
