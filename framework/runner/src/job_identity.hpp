// A job's identity: what determines its result, hashed (SHA-256). Two jobs with the same identity give the
// same result, so a resumed run reuses a stored job only when its identity is unchanged:
//   - the attitude version that scores it;
//   - the recording: its input's graph entry and the graph's vars, its name, and every file it was read
//     from with its absolute path, size and SHA-256 (a file changed behind the same name is another
//     recording);
//   - the filter: its plugin id, version, file and the file's SHA-256, and its graph entry (frame, gate);
//   - its parameters as resolved (defaults included);
//   - whether the scores without the mean error are computed.
#pragma once

#include <attitude/core/recording.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/experiment/results.hpp>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace attitude {

// The files a run has hashed, so that one shared by several recordings (a calibration set, the WMM file) is
// read once. Thread-safe.
class FileDigests {
 public:
  // "<absolute path> <size> <sha256>\n"; throws Error naming the file when it cannot be read.
  std::string line(const std::string &path);

 private:
  std::mutex mutex_;
  std::map<std::string, std::string> lines_;
};

// The recording's part (hashes its files: throws Error naming a file it cannot read).
std::string recording_identity_text(const Graph &g, const InputSpec &in, const Recording &r, FileDigests &digests);
// The filter's part (hashes the plugin file: throws Error naming it when it cannot be read).
std::string filter_identity_text(const FilterSpec &f, const FilterProvenance &p);
// The whole identity's text, and its hash (64 hex digits).
std::string job_identity_text(const std::string &attitude_version, const std::string &recording_text,
                              const std::string &filter_text,
                              const std::vector<std::pair<std::string, std::string>> &params, bool offset_removal);
std::string identity_hash(const std::string &identity_text);

}  // namespace attitude
