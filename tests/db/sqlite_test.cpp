#include "db/sqlite.h"

#include <gtest/gtest.h>

#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::scalar;
using testing::scalar_text;
using testing::TempDb;

TEST(DbSqlite, ReadWriteConnectionSetsThePragmas) {
  TempDb db;
  Connection c = db.open();
  EXPECT_EQ(scalar_text(c, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(scalar(c, "PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(scalar(c, "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(scalar(c, "PRAGMA busy_timeout"), 10000);
  EXPECT_EQ(scalar(c, "PRAGMA query_only"), 0);
}

TEST(DbSqlite, ReadOnlyConnectionIsQueryOnly) {
  TempDb db;
  { Connection c = db.open(); c.exec("CREATE TABLE t (x INTEGER) STRICT"); }
  Connection ro = db.open(OpenMode::read_only);
  EXPECT_TRUE(ro.is_read_only());
  EXPECT_EQ(scalar(ro, "PRAGMA query_only"), 1);
  EXPECT_EQ(scalar(ro, "PRAGMA foreign_keys"), 1);
  try {
    ro.exec("INSERT INTO t VALUES (1)");
    FAIL() << "insert on a read-only connection succeeded";
  } catch (const DbError& e) {
    EXPECT_EQ(e.primary_code(), 8);  // SQLITE_READONLY
  }
}

TEST(DbSqlite, ReadOnlyOpenOfMissingFileFails) {
  TempDb db;
  EXPECT_THROW(Connection::open(db.dir() + "/absent.sqlite", OpenMode::read_only), DbError);
}

TEST(DbSqlite, DbErrorCarriesExtendedCode) {
  TempDb db;
  Connection c = db.open();
  c.exec("CREATE TABLE t (x INTEGER UNIQUE) STRICT; INSERT INTO t VALUES (1);");
  try {
    c.exec("INSERT INTO t VALUES (1)");
    FAIL() << "duplicate accepted";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), 2067);  // SQLITE_CONSTRAINT_UNIQUE
    EXPECT_EQ(e.primary_code(), 19);
    EXPECT_NE(std::string(e.what()).find("UNIQUE"), std::string::npos);
  }
  EXPECT_THROW(c.prepare("SELEC 1"), DbError);
}

TEST(DbSqlite, StatementBindsAndReadsTypedValues) {
  TempDb db;
  Connection c = db.open();
  c.exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT, n TEXT) STRICT");
  c.prepare("INSERT INTO t VALUES (?1, ?2, ?3, ?4)")
      .bind_all(std::int64_t{1} << 40, 2.5, std::string("h\xc3\xa9llo"), std::optional<std::string>{})
      .run();
  Statement s = c.prepare("SELECT i, r, s, n FROM t");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_int64(0), std::int64_t{1} << 40);
  EXPECT_EQ(s.column_double(1), 2.5);
  EXPECT_EQ(s.column_text(2), "h\xc3\xa9llo");
  EXPECT_TRUE(s.is_null(3));
  EXPECT_FALSE(s.column_optional_text(3).has_value());
  EXPECT_EQ(s.column_name(1), "r");
  EXPECT_FALSE(s.step());
}

TEST(DbSqlite, ImmediateTransactionRollsBackUnlessCommitted) {
  TempDb db;
  Connection c = db.open();
  c.exec("CREATE TABLE t (x INTEGER) STRICT");
  {
    ImmediateTransaction tx(c);
    c.exec("INSERT INTO t VALUES (1)");
    EXPECT_TRUE(c.in_transaction());
  }
  EXPECT_FALSE(c.in_transaction());
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM t"), 0);
  {
    ImmediateTransaction tx(c);
    c.exec("INSERT INTO t VALUES (2)");
    tx.commit();
  }
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM t"), 1);
}

TEST(DbSqlite, ImmediateTransactionHoldsTheWriteLock) {
  TempDb db;
  Connection a = db.open();
  a.exec("CREATE TABLE t (x INTEGER) STRICT");
  Connection b = Connection::open(db.path(), OpenMode::read_write, std::chrono::milliseconds(50));
  ImmediateTransaction tx(a);
  try {
    ImmediateTransaction other(b);
    FAIL() << "second BEGIN IMMEDIATE did not block";
  } catch (const DbError& e) {
    EXPECT_EQ(e.primary_code(), 5);  // SQLITE_BUSY after the 50 ms busy timeout
  }
  EXPECT_EQ(scalar(b, "SELECT count(*) FROM t"), 0);  // WAL: readers are not blocked
}

TEST(DbSqlite, CachedStatementIsResetAfterUse) {
  TempDb db;
  Connection c = db.open();
  c.exec("CREATE TABLE t (x INTEGER) STRICT; INSERT INTO t VALUES (1), (2), (3);");
  for (int round = 0; round < 3; ++round) {
    auto s = c.cached("SELECT x FROM t ORDER BY x");
    ASSERT_TRUE(s->step());
    EXPECT_EQ(s->column_int(0), 1);  // starts from the first row again: reset on scope exit
  }
  EXPECT_FALSE(c.in_transaction());
}

}  // namespace
}  // namespace sievebench::db
