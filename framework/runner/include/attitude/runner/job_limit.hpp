// The limit on the jobs of one run. A graph making more jobs than RunOptions::max_jobs is refused before
// anything is built or read beyond one recording per input; the refusal says how many jobs the graph makes
// and how long they would take, from a measured rate (docs/graph.md, "Limits"):
//   - each filter (its first parameter set) runs on a synthetic 100 Hz recording (20 s of motion, with the
//     magnetometer) for at least kCalibrationSeconds, in a child process with a time limit, which gives its
//     samples per second on one thread of this machine;
//   - each recording of an input is taken to have as many samples as the input's first recording (read to
//     count them);
//   - the jobs share the run's worker threads perfectly.
// The figure is an estimate of the filters' work alone (reading and scoring come on top), so it is low.
#pragma once

#include <attitude/experiment/graph.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace attitude {

constexpr double kCalibrationSeconds = 0.2;

// What is known of one input's recordings before they are read.
struct InputSize {
  std::string name;
  std::size_t recordings = 0;
  std::size_t first_samples = 0;  // samples of its first recording (0: it could not be read)
  std::string first;              // that recording's name
};

// The filter's samples per second on a synthetic recording, measured in a child process (0 if the
// calibration failed; `why` then says how).
double measure_filter_rate(const FilterSpec &f, std::string &why);

// The refusal of a graph making `jobs` > max_jobs jobs over these inputs, run on `workers` threads.
std::string job_limit_message(const Graph &g, const std::vector<InputSize> &inputs, std::size_t jobs,
                              std::size_t max_jobs, unsigned workers);

// "3.2 days", "5.1 h", "12 min", "40 s".
std::string human_duration(double seconds);

}  // namespace attitude
