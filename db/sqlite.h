// Thin RAII layer over the SQLite C API: Connection, Statement, ImmediateTransaction, DbError.
//
// Contract (docs/architecture.md §7, docs/queue-and-slurm.md §1.1): every read-write connection is opened the same
// way (journal_mode=WAL, synchronous=NORMAL, busy_timeout, foreign_keys=ON) and every write
// transaction is BEGIN IMMEDIATE. The database must live on a local disk (WAL needs shared memory
// between processes of one host). A Connection is used by one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

struct sqlite3;
struct sqlite3_stmt;

namespace sievebench::db {

// Any SQLite failure. `code()` is the extended result code (e.g. 2067 = SQLITE_CONSTRAINT_UNIQUE,
// 5 = SQLITE_BUSY, 8 = SQLITE_READONLY); what() carries SQLite's message and the failing SQL.
class DbError : public std::runtime_error {
 public:
  DbError(int extended_code, const std::string& message);
  int code() const noexcept { return code_; }
  int primary_code() const noexcept { return code_ & 0xff; }

 private:
  int code_;
};

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters are 1-based, as in SQL (`?1`, `?2`, ...). Text is copied (SQLITE_TRANSIENT).
  Statement& bind(int index, std::nullptr_t);
  Statement& bind(int index, int value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, bool value);
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const std::string& value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, nullptr);
  }
  // Binds the arguments to ?1, ?2, ... in order.
  template <class... Args>
  Statement& bind_all(const Args&... args) {
    int i = 0;
    (bind(++i, args), ...);
    return *this;
  }

  // Advances; true if a row is available, false when done. Throws DbError on failure.
  bool step();
  // Steps a statement that returns no rows (or whose rows are ignored) to completion.
  void run();
  void reset() noexcept;
  void clear_bindings() noexcept;

  int column_count() const;
  std::string column_name(int col) const;
  // SQLITE_INTEGER=1, SQLITE_FLOAT=2, SQLITE_TEXT=3, SQLITE_BLOB=4, SQLITE_NULL=5.
  int column_type(int col) const;
  bool is_null(int col) const;
  std::int64_t column_int64(int col) const;
  int column_int(int col) const;
  double column_double(int col) const;
  std::string column_text(int col) const;
  std::optional<std::int64_t> column_optional_int64(int col) const;
  std::optional<double> column_optional_double(int col) const;
  std::optional<std::string> column_optional_text(int col) const;

  // True if the prepared statement makes no direct change to the database file.
  bool is_read_only() const;
  // SQL text after the first statement (non-empty when several statements were given).
  const std::string& tail() const { return tail_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  std::string tail_;
};

// A statement borrowed from a Connection's cache; reset and unbound when it goes out of scope so no
// read transaction is left open.
class CachedStatement {
 public:
  explicit CachedStatement(Statement& s) : s_(&s) {}
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  ~CachedStatement() {
    s_->reset();
    s_->clear_bindings();
  }
  Statement* operator->() { return s_; }
  Statement& operator*() { return *s_; }

 private:
  Statement* s_;
};

enum class OpenMode { read_write, read_only };

class Connection {
 public:
  static constexpr std::chrono::milliseconds kDefaultBusyTimeout{10000};

  // read_write creates the file if needed, refuses (db::DatabaseRefused, nothing written) a file
  // that is not ours or is damaged (db/ownership.h: application_id, PRAGMA quick_check), then sets
  // WAL, synchronous=NORMAL, busy_timeout, foreign_keys=ON. read_only opens with
  // SQLITE_OPEN_READONLY and never writes: busy_timeout, foreign_keys, `PRAGMA query_only=ON`,
  // SQLITE_DBCONFIG_DEFENSIVE, no FTS3 tokenizer registration, no extension loading,
  // and an authorizer that refuses ATTACH/DETACH, PRAGMA assignments, fts3_tokenizer() and
  // load_extension(), so arbitrary user SQL on it cannot change anything. A WAL database whose -shm
  // cannot be created (no write access to its directory, read-only mount) and that has no -wal
  // file is read as immutable.
  static Connection open(const std::string& path, OpenMode mode = OpenMode::read_write,
                         std::chrono::milliseconds busy_timeout = kDefaultBusyTimeout);

  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  // Runs one or more statements without results (schema scripts, pragmas).
  void exec(std::string_view sql);
  Statement prepare(std::string_view sql);
  // Prepared once per connection and reused (keyed by the SQL text).
  CachedStatement cached(std::string_view sql);

  // Highest parameter number a statement may use (SQLITE_LIMIT_VARIABLE_NUMBER; 32766 by default
  // since SQLite 3.32, 999 before). Multi-row inserts size their batches to it.
  int max_variables() const;
  // Lowers that limit for this connection (sqlite3_limit; cannot raise it above the build's
  // maximum), e.g. to exercise the batch sizing of a build compiled with 999. Returns the new limit.
  int set_max_variables(int n);
  // Lowers the SQLITE_LIMIT_* of this connection for SQL typed by a user (`query --sql`): statement
  // and value length, columns, expression depth, compound selects, program size, function
  // arguments, no attached databases, LIKE pattern length, parameters, trigger depth.
  void restrict_for_untrusted_sql();
  // Current value of one SQLITE_LIMIT_* (sqlite3_limit with -1).
  int limit(int id) const;
  // True if `sql` holds no statement (only whitespace, semicolons and comments).
  bool only_comments(std::string_view sql);
  std::int64_t changes() const;
  std::int64_t last_insert_rowid() const;
  bool in_transaction() const;
  bool is_read_only() const { return mode_ == OpenMode::read_only; }
  const std::string& path() const { return path_; }

 private:
  friend class TimeLimit;
  Connection(sqlite3* db, OpenMode mode, std::string path);
  void close() noexcept;

  sqlite3* db_ = nullptr;
  OpenMode mode_ = OpenMode::read_write;
  std::string path_;
  std::map<std::string, std::unique_ptr<Statement>, std::less<>> cache_;
};

// While alive, statements on the connection fail with SQLITE_INTERRUPT (DbError, primary code 9)
// once `limit` of wall time has passed since construction (sqlite3_progress_handler). Not nestable;
// the connection must outlive it.
class TimeLimit {
 public:
  TimeLimit(Connection& c, std::chrono::duration<double> limit);
  TimeLimit(const TimeLimit&) = delete;
  TimeLimit& operator=(const TimeLimit&) = delete;
  ~TimeLimit();
  // True once the deadline has passed (the progress handler's test).
  bool check_expired();
  bool expired() const { return expired_; }

 private:
  Connection& c_;
  std::chrono::steady_clock::time_point deadline_;
  bool expired_ = false;
};

// BEGIN IMMEDIATE on construction (takes the write lock now, honouring busy_timeout); ROLLBACK in
// the destructor unless commit() succeeded. Not nestable.
class ImmediateTransaction {
 public:
  explicit ImmediateTransaction(Connection& c);
  ImmediateTransaction(const ImmediateTransaction&) = delete;
  ImmediateTransaction& operator=(const ImmediateTransaction&) = delete;
  ~ImmediateTransaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace sievebench::db
