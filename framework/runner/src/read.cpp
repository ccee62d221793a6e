// Reading a run's recordings: which ones this shard reads, and reading one.
#include <algorithm>
#include <attitude/experiment/provenance.hpp>

#include "job_identity.hpp"
#include "run_state.hpp"

namespace attitude {

std::vector<uint8_t> recordings_needed(const Run &run) {
  // Those the shard's jobs (not resumed) need, and with a sink that reads every recording (recording-stats),
  // on shard 0, every one (for its statistics).
  std::vector<uint8_t> needed(run.items.size(), 0);
  for (const Job &j : run.jobs) needed[j.item] = 1;
  const bool every = std::any_of(run.g.sinks.begin(), run.g.sinks.end(),
                                 [](const SinkSpec &s) { return s.sink->reads_every_recording(); });
  if (every && run.sum.shard == 0) std::fill(needed.begin(), needed.end(), 1);
  return needed;
}

std::shared_ptr<const Recording> load_recording(Run &run, std::size_t i) {
  RecordingSummary &rs = run.sum.recordings[i];
  auto rec = std::make_shared<Recording>();
  try {
    const InputItem &it = run.items[i];
    // Packed (never held whole) unless something needs the samples or the ground truth whole: the
    // detectors (which rewrite the samples), a sink given the estimates (series writes the recording's
    // data), offset removal (the mean error over every estimate).
    const bool packed = it.spec->detectors.empty() && !run.keep_estimates;
    *rec = packed ? it.list->read_packed(it.index) : it.list->read(it.index);
    apply_detectors(*rec, it.spec->detectors);
    rs.name = rec->name;
    rs.info = rec->info;
    rs.files = input_files(rec->inputs.empty() ? std::vector<std::string>{rec->source} : rec->inputs);
    for (const auto &w : rec->warnings) rs.info["warnings"] += (rs.info["warnings"].empty() ? "" : "; ") + w;
    rs.stats = recording_stats(*rec);
    rs.samples = rec->size();
  } catch (const std::exception &e) {
    rs.ok = false;
    rs.error = e.what();
    return std::shared_ptr<const Recording>();
  }
  if (run.journal) {
    try {
      run.recording_ids[i] = recording_identity_text(run.g, *run.items[i].spec, *rec, run.digests);
    } catch (const std::exception &e) {  // its jobs run, but are not journalled (nor resumed)
      run.tell(RunMessage::warning, rec->name + ": no identity (" + e.what() + "): its jobs are not kept in " +
                                        kJournalFile);
    }
  }
  for (const auto &sink : run.g.sinks) {
    std::vector<std::string> files;
    try {
      sink.sink->recording(*rec, i, run.sink_run, files);
    } catch (const std::exception &e) {
      std::lock_guard<std::mutex> lock(run.mutex);
      run.sum.problems.push_back(e.what());
    }
    std::lock_guard<std::mutex> lock(run.mutex);
    run.sum.files.insert(run.sum.files.end(), files.begin(), files.end());
  }
  return std::shared_ptr<const Recording>(std::move(rec));
}

}  // namespace attitude
