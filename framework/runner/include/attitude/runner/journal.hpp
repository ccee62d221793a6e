// The results journal: every finished job of a run committed to an SQLite database in the output folder,
// <out>/results.sqlite (docs/results-journal.md gives the schema, for queries with SQL or pandas).
//   - One transaction per job, in WAL mode with full synchronisation: a process killed at any moment (or a
//     power cut) loses at most the jobs in flight.
//   - A job is stored under its identity (job_identity.hpp): what determines its result. `--resume` reuses
//     exactly the stored jobs whose identity a job of the new run has.
//   - run.json, the tables and the report are derived from the stored jobs at the end of the run.
// Thread rule: one Journal per run, used by any of the run's threads (calls are serialised inside); never
// from a forked child (isolated jobs report to the parent, which commits).
#pragma once

#include <attitude/experiment/results.hpp>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace attitude {

// The journal's file name in an output folder.
inline constexpr const char *kJournalFile = "results.sqlite";
// The schema's version (meta key "schema"); a journal of another version is not resumed from.
inline constexpr int kJournalSchema = 1;

// A stored job: its result as run.json holds it, the files it wrote, its identity.
struct JournalJob {
  std::string identity;       // 64 hex digits (job_identity.hpp)
  std::string identity_text;  // what the identity hashes, readable
  JobResult result;
  std::vector<std::string> files;
  std::vector<std::pair<std::string, std::string>> params;  // the resolved parameters (key, value text)
};

// The run a journal belongs to (its meta table).
struct JournalRun {
  std::string experiment, graph_path, graph_hash, graph_text, attitude_version;
  std::size_t shard = 0, shards = 1, jobs_total = 0;
};

// The header of a run's summary (its counts and graph), as a journal records it.
JournalRun journal_run(const RunSummary &s);

class Journal {
 public:
  // Opens <dir>/results.sqlite, creating it (and its tables) if absent. keep = false (a fresh run): every
  // stored job is dropped first. A journal that cannot be read as one (another schema, a damaged file) is
  // set aside as results.sqlite.damaged-<n> when keep is false, and refused (Error naming the file) when
  // keep is true. Throws Error "<file>: <what>" when the database cannot be opened or written.
  Journal(const std::string &dir, bool keep);
  ~Journal();
  Journal(const Journal &) = delete;
  Journal &operator=(const Journal &) = delete;

  const std::string &path() const { return path_; }
  // Records the run (meta table), replacing what an earlier run recorded.
  void set_run(const JournalRun &run);
  JournalRun run() const;
  // How many jobs are stored.
  std::size_t size() const;
  // The stored job with this identity, if any.
  std::optional<JournalJob> find(const std::string &identity) const;
  // Stores one finished job (replacing a stored one of the same identity), in one transaction, durably.
  void commit(const JournalJob &job);
  // Drops the stored jobs whose identity is not in `keep`; returns how many were dropped.
  std::size_t retain(const std::set<std::string> &keep);
  // Every stored job, by job index.
  std::vector<JournalJob> jobs() const;

  struct Db;  // the connection (journal.cpp)

 private:
  std::string path_;
  std::unique_ptr<Db> db_;
};

// Combines the journals of a run's shards into `out_dir`'s (a fresh one, with `run` as its header): every
// job of every shard. Throws Error naming a shard's journal that is missing or cannot be read.
void merge_journals(const std::vector<std::string> &shard_dirs, const std::string &out_dir, const JournalRun &run);

}  // namespace attitude
