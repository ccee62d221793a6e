// Inputs and sinks as kinds behind a registry.
//
// A graph's `inputs` and `sinks` entries each name a kind by their `type`. The kinds are registered in one
// place (framework/experiment/src/kinds.cpp); each lives in a file of its own (src/inputs/, src/sinks/).
//   - An input kind parses its YAML into an InputConfig, which lists its recordings (a RecordingList, known
//     before anything is read, so that every shard sees the same list) and reads one of them.
//   - A sink kind parses its YAML into a Sink, which receives each recording read and each finished job,
//     and finishes the run (tables, the report).
// docs/architecture.md says how to add one.
#pragma once

#include <attitude/core/recording.hpp>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace attitude {

struct InputSpec;

// The recordings one input designates in a run.
class RecordingList {
 public:
  virtual ~RecordingList() = default;
  virtual std::size_t size() const = 0;
  // The recording's name before it is read (the name it gets once read may be more precise).
  virtual std::string name(std::size_t i) const = 0;
  // Reads recording i; thread-safe (recordings are read in parallel); throws Error naming the file.
  virtual Recording read(std::size_t i) const = 0;
};

// An input's own options, as its kind parsed them (InputSpec::config).
class InputConfig {
 public:
  virtual ~InputConfig() = default;
  // The recordings of the input. What makes the list empty goes to `problems` as
  // "<pos>: input '<name>': <why>", what the listing decided to `notes`.
  virtual std::unique_ptr<RecordingList> list(const InputSpec &in, std::vector<std::string> &notes,
                                              std::vector<std::string> &problems) const = 0;
};

// The registered input kinds' types, in registration order ("broad", "tyrex").
std::vector<std::string> input_kind_names();

}  // namespace attitude
