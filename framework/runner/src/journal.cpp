// The results journal over SQLite: the schema, one transaction per job, reading stored jobs back.
#include <sqlite3.h>

#include <attitude/core/error.hpp>
#include <attitude/core/metrics.hpp>
#include <attitude/runner/journal.hpp>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <mutex>

namespace attitude {
namespace {

namespace fs = std::filesystem;

// The schema (docs/results-journal.md). Scores and parameters also sit in tables of their own, so that a
// user can query them; result_json is the job exactly as run.json holds it (what a resumed run reuses).
const char *const kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS jobs(
  identity TEXT PRIMARY KEY,
  job_index INTEGER NOT NULL,
  filter TEXT NOT NULL,
  filter_index INTEGER NOT NULL,
  param_set INTEGER NOT NULL,
  recording TEXT NOT NULL,
  recording_index INTEGER NOT NULL,
  ok INTEGER NOT NULL,
  error TEXT NOT NULL,
  seconds REAL,
  samples INTEGER NOT NULL,
  n INTEGER NOT NULL,
  n_offset_removed INTEGER NOT NULL,
  identity_text TEXT NOT NULL,
  result_json TEXT NOT NULL,
  committed_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS scores(
  identity TEXT NOT NULL REFERENCES jobs(identity) ON DELETE CASCADE,
  offset_removed INTEGER NOT NULL,
  metric TEXT NOT NULL,
  value REAL,
  PRIMARY KEY(identity, offset_removed, metric));
CREATE TABLE IF NOT EXISTS params(
  identity TEXT NOT NULL REFERENCES jobs(identity) ON DELETE CASCADE,
  key TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY(identity, key));
CREATE VIEW IF NOT EXISTS job_scores AS
  SELECT j.job_index, j.filter, j.recording, j.ok, j.n, s.metric, s.value
  FROM jobs j JOIN scores s ON s.identity = j.identity AND s.offset_removed = 0;
)sql";

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

struct Journal::Db {
  sqlite3 *db = nullptr;
  std::string file;
  mutable std::mutex mutex;

  [[noreturn]] void fail(const std::string &what) const {
    throw Error(file + ": " + what + (db ? std::string(": ") + sqlite3_errmsg(db) : std::string()));
  }
  void exec(const char *sql) const {
    char *msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      const std::string m = msg ? msg : "unknown error";
      sqlite3_free(msg);
      throw Error(file + ": " + m);
    }
  }
  ~Db() {
    if (db) sqlite3_close_v2(db);
  }
};

// A prepared statement, finalised on scope exit.
class Stmt {
 public:
  Stmt(const Journal::Db &d, const char *sql) : d_(d) {
    if (sqlite3_prepare_v2(d.db, sql, -1, &s_, nullptr) != SQLITE_OK) d.fail("cannot prepare a statement");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt &) = delete;
  Stmt &operator=(const Stmt &) = delete;
  Stmt &text(int i, const std::string &v) {
    sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt &integer(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Stmt &real(int i, double v) {  // non-finite: NULL
    if (std::isfinite(v))
      sqlite3_bind_double(s_, i, v);
    else
      sqlite3_bind_null(s_, i);
    return *this;
  }
  // Steps once: true while a row is there.
  bool step() {
    const int r = sqlite3_step(s_);
    if (r == SQLITE_ROW) return true;
    if (r != SQLITE_DONE) d_.fail("a statement failed");
    return false;
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  std::string column_text(int i) const {
    const unsigned char *t = sqlite3_column_text(s_, i);
    return t ? std::string(reinterpret_cast<const char *>(t), static_cast<std::size_t>(sqlite3_column_bytes(s_, i)))
             : std::string();
  }
  long long column_int(int i) const { return sqlite3_column_int64(s_, i); }

 private:
  const Journal::Db &d_;
  sqlite3_stmt *s_ = nullptr;
};

namespace {

// Opens the file and checks that it is a journal of this schema ("" = fine, else why not).
std::string open_db(Journal::Db &d) {
  if (sqlite3_open_v2(d.file.c_str(), &d.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK)
    return d.db ? sqlite3_errmsg(d.db) : "cannot open";
  sqlite3_busy_timeout(d.db, 10000);
  try {
    d.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
    d.exec(kSchema);
    Stmt s(d, "SELECT value FROM meta WHERE key = 'schema'");
    if (s.step() && s.column_text(0) != std::to_string(kJournalSchema))
      return "a journal of schema " + s.column_text(0) + " (this program writes schema " +
             std::to_string(kJournalSchema) + ")";
  } catch (const Error &e) {
    return e.what();
  }
  return {};
}

// `file` moved aside as <file>.damaged-<n> (with its -wal and -shm files); returns the new name.
std::string set_aside(const std::string &file) {
  for (int n = 1;; ++n) {
    const std::string to = file + ".damaged-" + std::to_string(n);
    std::error_code ec;
    if (fs::exists(to, ec)) continue;
    fs::rename(file, to, ec);
    for (const char *ext : {"-wal", "-shm"}) {
      std::error_code ignored;
      if (fs::exists(file + ext, ignored)) fs::rename(file + ext, to + ext, ignored);
    }
    if (ec) throw Error(file + ": cannot set the unreadable journal aside: " + ec.message());
    return to;
  }
}

}  // namespace

JournalRun journal_run(const RunSummary &s) {
  JournalRun h;
  h.experiment = s.experiment;
  h.graph_path = s.graph_path;
  h.graph_hash = s.graph_hash;
  h.graph_text = s.graph_text;
  h.attitude_version = s.attitude_version;
  h.shard = s.shard;
  h.shards = s.shards;
  h.jobs_total = s.jobs_total;
  return h;
}

Journal::Journal(const std::string &dir, bool keep) : path_((fs::path(dir) / kJournalFile).string()) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  db_ = std::make_unique<Db>();
  db_->file = path_;
  std::string why = open_db(*db_);
  if (!why.empty()) {
    if (keep) throw Error(path_ + ": cannot resume from it: " + why);
    db_.reset();
    const std::string aside = set_aside(path_);
    db_ = std::make_unique<Db>();
    db_->file = path_;
    why = open_db(*db_);
    if (!why.empty()) throw Error(path_ + ": " + why + " (an unreadable journal was moved to " + aside + ")");
  }
  if (!keep) db_->exec("BEGIN; DELETE FROM params; DELETE FROM scores; DELETE FROM jobs; COMMIT;");
}

Journal::~Journal() = default;

void Journal::set_run(const JournalRun &r) {
  std::lock_guard<std::mutex> lock(db_->mutex);
  db_->exec("BEGIN IMMEDIATE");
  try {
    Stmt s(*db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)");
    const std::vector<std::pair<const char *, std::string>> kv = {{"schema", std::to_string(kJournalSchema)},
                                                                  {"experiment", r.experiment},
                                                                  {"graph_path", r.graph_path},
                                                                  {"graph_hash", r.graph_hash},
                                                                  {"graph_text", r.graph_text},
                                                                  {"attitude_version", r.attitude_version},
                                                                  {"shard", std::to_string(r.shard)},
                                                                  {"shards", std::to_string(r.shards)},
                                                                  {"jobs_total", std::to_string(r.jobs_total)}};
    for (const auto &[k, v] : kv) {
      s.text(1, k).text(2, v).step();
      s.reset();
    }
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

JournalRun Journal::run() const {
  std::lock_guard<std::mutex> lock(db_->mutex);
  JournalRun r;
  Stmt s(*db_, "SELECT key, value FROM meta");
  while (s.step()) {
    const std::string k = s.column_text(0), v = s.column_text(1);
    auto count = [&] { return static_cast<std::size_t>(std::strtoull(v.c_str(), nullptr, 10)); };
    if (k == "experiment") r.experiment = v;
    if (k == "graph_path") r.graph_path = v;
    if (k == "graph_hash") r.graph_hash = v;
    if (k == "graph_text") r.graph_text = v;
    if (k == "attitude_version") r.attitude_version = v;
    if (k == "shard") r.shard = count();
    if (k == "shards") r.shards = count();
    if (k == "jobs_total") r.jobs_total = count();
  }
  return r;
}

std::size_t Journal::size() const {
  std::lock_guard<std::mutex> lock(db_->mutex);
  Stmt s(*db_, "SELECT COUNT(*) FROM jobs");
  return s.step() ? static_cast<std::size_t>(s.column_int(0)) : 0;
}

namespace {

JournalJob job_from_row(const Journal::Db &d, Stmt &s) {
  JournalJob j;
  j.identity = s.column_text(0);
  j.identity_text = s.column_text(1);
  try {
    j.result = job_from_json(s.column_text(2), j.files);
  } catch (const std::exception &e) {
    throw Error(d.file + ": the stored job " + j.identity + " is unreadable: " + e.what());
  }
  Stmt p(d, "SELECT key, value FROM params WHERE identity = ?1 ORDER BY rowid");
  p.text(1, j.identity);
  while (p.step()) j.params.emplace_back(p.column_text(0), p.column_text(1));
  return j;
}

}  // namespace

std::optional<JournalJob> Journal::find(const std::string &identity) const {
  std::lock_guard<std::mutex> lock(db_->mutex);
  Stmt s(*db_, "SELECT identity, identity_text, result_json FROM jobs WHERE identity = ?1");
  s.text(1, identity);
  if (!s.step()) return std::nullopt;
  return job_from_row(*db_, s);
}

void Journal::commit(const JournalJob &job) {
  const JobResult &r = job.result;
  const std::string json = job_to_json(r, job.files);
  std::lock_guard<std::mutex> lock(db_->mutex);
  db_->exec("BEGIN IMMEDIATE");
  try {
    {
      Stmt del(*db_, "DELETE FROM jobs WHERE identity = ?1");
      del.text(1, job.identity).step();
    }
    Stmt s(*db_,
           "INSERT INTO jobs(identity, job_index, filter, filter_index, param_set, recording, recording_index, ok, "
           "error, seconds, samples, n, n_offset_removed, identity_text, result_json, committed_at) "
           "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
    s.text(1, job.identity)
        .integer(2, static_cast<long long>(r.index))
        .text(3, r.filter_label)
        .integer(4, static_cast<long long>(r.filter_index))
        .integer(5, static_cast<long long>(r.param_set))
        .text(6, r.recording)
        .integer(7, static_cast<long long>(r.recording_index))
        .integer(8, r.ok ? 1 : 0)
        .text(9, r.error)
        .real(10, r.seconds)
        .integer(11, static_cast<long long>(r.samples))
        .integer(12, static_cast<long long>(r.scores.n))
        .integer(13, static_cast<long long>(r.scores_offset_removed.n))
        .text(14, job.identity_text)
        .text(15, json)
        .text(16, utc_now())
        .step();
    Stmt sc(*db_, "INSERT INTO scores(identity, offset_removed, metric, value) VALUES(?1, ?2, ?3, ?4)");
    for (const int off : {0, 1}) {
      const Scores &v = off ? r.scores_offset_removed : r.scores;
      for (const auto &m : metric_catalog()) {
        sc.text(1, job.identity).integer(2, off).text(3, m.id).real(4, v.n ? v.*(m.field) : NAN).step();
        sc.reset();
      }
    }
    Stmt pa(*db_, "INSERT INTO params(identity, key, value) VALUES(?1, ?2, ?3)");
    for (const auto &[k, v] : job.params) {
      pa.text(1, job.identity).text(2, k).text(3, v).step();
      pa.reset();
    }
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::size_t Journal::retain(const std::set<std::string> &keep) {
  std::vector<std::string> drop;
  {
    std::lock_guard<std::mutex> lock(db_->mutex);
    Stmt s(*db_, "SELECT identity FROM jobs");
    while (s.step())
      if (!keep.count(s.column_text(0))) drop.push_back(s.column_text(0));
    if (drop.empty()) return 0;
    db_->exec("BEGIN IMMEDIATE");
    try {
      Stmt d(*db_, "DELETE FROM jobs WHERE identity = ?1");
      for (const auto &id : drop) {
        d.text(1, id).step();
        d.reset();
      }
      db_->exec("COMMIT");
    } catch (...) {
      sqlite3_exec(db_->db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  return drop.size();
}

std::vector<JournalJob> Journal::jobs() const {
  std::lock_guard<std::mutex> lock(db_->mutex);
  std::vector<JournalJob> out;
  Stmt s(*db_, "SELECT identity, identity_text, result_json FROM jobs ORDER BY job_index, identity");
  while (s.step()) out.push_back(job_from_row(*db_, s));
  return out;
}

void merge_journals(const std::vector<std::string> &shard_dirs, const std::string &out_dir, const JournalRun &run) {
  Journal merged(out_dir, false);
  merged.set_run(run);
  for (const auto &dir : shard_dirs) {
    const std::string file = (fs::path(dir) / kJournalFile).string();
    std::error_code ec;
    if (!fs::exists(file, ec)) throw Error(file + ": missing (each shard's run writes its journal)");
    const Journal shard(dir, true);
    for (const JournalJob &j : shard.jobs()) merged.commit(j);
  }
}

}  // namespace attitude
