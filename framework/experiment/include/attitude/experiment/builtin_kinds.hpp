// The options of the built-in input and sink kinds, for the code that needs them beyond the kind itself
// (tests, the report). The kinds themselves are in framework/experiment/src/inputs/ and src/sinks/.
#pragma once

#include <attitude/experiment/kinds.hpp>
#include <attitude/smartphone/pipeline.hpp>
#include <string>
#include <vector>

namespace attitude {

// {type: broad, paths, fallback}: BROAD .mat files (docs/graph.md).
struct BroadInput : InputConfig {
  std::vector<std::string> paths;     // glob patterns, variables substituted
  std::vector<std::string> fallback;  // used when `paths` match no file
  std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                      std::vector<std::string> &problems) const override;
};

// {type: tyrex, root, manifest, wmm, ...}: the smartphone benchmark's recordings (docs/graph.md).
struct TyrexInput : InputConfig {
  TyrexOptions options;  // root, selection, rate, calibration, ...
  std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                      std::vector<std::string> &problems) const override;
};

}  // namespace attitude
