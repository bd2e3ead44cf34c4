#include "db/migrations.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/records.h"
#include "db/result_store.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::scalar;
using testing::scalar_text;
using testing::TempDb;

TEST(DbMigrations, FreshDatabaseReachesLatestVersion) {
  TempDb db;
  Connection c = db.open();
  EXPECT_EQ(schema_version(c), 0);
  EXPECT_EQ(migrate(c), latest_schema_version());
  EXPECT_EQ(scalar(c, "PRAGMA user_version"), latest_schema_version());
  EXPECT_GE(latest_schema_version(), 1);
}

TEST(DbMigrations, MigrateIsIdempotent) {
  TempDb db;
  {
    Connection c = db.open();
    migrate(c);
  }
  Connection c = db.open();
  const auto objects = scalar(c, "SELECT count(*) FROM sqlite_schema");
  EXPECT_EQ(migrate(c), latest_schema_version());
  EXPECT_EQ(migrate(c), latest_schema_version());
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM sqlite_schema"), objects);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM failure_classes"), static_cast<std::int64_t>(kFailureClassNames.size()));
}

TEST(DbMigrations, IntegrityAndForeignKeyChecksPass) {
  TempDb db;
  Connection c = db.open_migrated();
  EXPECT_EQ(scalar_text(c, "PRAGMA integrity_check"), "ok");
  Statement fk = c.prepare("PRAGMA foreign_key_check");
  EXPECT_FALSE(fk.step());
}

TEST(DbMigrations, AllViewsCompile) {
  TempDb db;
  Connection c = db.open_migrated();
  std::set<std::string> views;
  Statement s = c.prepare("SELECT name FROM sqlite_schema WHERE type = 'view'");
  while (s.step()) views.insert(s.column_text(0));
  // Every documented view exists (later migrations may add more: each is compiled below).
  for (const std::string v : {"v_runs", "v_run_axes", "v_residuals", "v_fits", "v_fit_params", "v_failures",
                              "v_parameter_spread"}) {
    EXPECT_TRUE(views.count(v)) << v;
  }
  for (const auto& v : views) {
    EXPECT_NO_THROW(c.prepare("SELECT * FROM " + v).step()) << v;
  }
}

// Schema objects (type, name, SQL text) of a database, sorted.
std::set<std::string> schema_objects(Connection& c) {
  std::set<std::string> out;
  Statement s = c.prepare("SELECT type || ' ' || name || ' ' || coalesce(sql, '') FROM sqlite_schema");
  while (s.step()) out.insert(s.column_text(0));
  return out;
}

// A database written by the build before sieve intervals (schema version latest - 1, holding a run
// and its class fit) migrates: the run, its curves and fits are unchanged, it has no intervals,
// and the new tables take a run with intervals.
TEST(DbMigrations, DatabaseBeforeSieveIntervalsMigrates) {
  const int before = latest_schema_version() - 1;
  // The previous schema exactly: the first `before` scripts on a fresh file.
  TempDb reference;
  std::set<std::string> old_schema;
  {
    Connection r = reference.open();
    for (int v = 0; v < before; ++v) r.exec(migration_scripts()[static_cast<std::size_t>(v)]);
    old_schema = schema_objects(r);
  }
  TempDb db;
  {
    Connection c = db.open_migrated();
    insert_sweep(c, testing::make_sweep("old"), testing::make_jobs(2), 1.0);
    const auto j = claim_next(c, testing::worker("w"), 60.0, 2.0);
    const RunId run = *complete(c, j->id, j->attempt, "w", testing::make_run(5, 3), 3.0);
    FitRecord f;
    f.run_id = run;
    f.scope = 0;
    f.model = "first_order";
    f.status = "ok";
    upsert_fit(c, f);
    // Back to the previous version: drop what the last migration adds, and check that this is
    // exactly the previous schema.
    c.exec("DROP VIEW v_interval_fits; DROP VIEW v_interval_residuals; DROP TABLE interval_fits;"
           " DROP TABLE interval_samples; DROP TABLE sieve_intervals; PRAGMA user_version = " +
           std::to_string(before));
    ASSERT_EQ(schema_objects(c), old_schema);
  }
  Connection c = db.open();
  EXPECT_EQ(schema_version(c), before);
  EXPECT_EQ(migrate(c), latest_schema_version());
  EXPECT_EQ(scalar_text(c, "PRAGMA integrity_check"), "ok");
  Statement fk = c.prepare("PRAGMA foreign_key_check");
  EXPECT_FALSE(fk.step());
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM residual_samples"), 10);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM fits"), 1);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM v_fits"), 1);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM sieve_intervals"), 0);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM interval_fits"), 0);
  const RunId old_run{scalar(c, "SELECT id FROM runs")};
  EXPECT_TRUE(load_interval_curves(c, old_run).empty());
  EXPECT_EQ(load_residual_curves(c, old_run).size(), 2u);
  // The second job completes on the migrated file with intervals.
  const auto j = claim_next(c, testing::worker("w"), 60.0, 4.0);
  ASSERT_TRUE(j);
  RunRecord r = testing::make_run(3, 0);
  r.intervals = {{0, 0.002, 0.004, r.classes[0].initial_count, r.classes[0].initial_mass_kg},
                 {1, 0.004, 0.01, r.classes[1].initial_count, r.classes[1].initial_mass_kg}};
  for (auto& s : r.samples) {
    s.interval_mass_kg = s.mass_kg;
    s.interval_count = s.count;
  }
  const RunId run = *complete(c, j->id, j->attempt, "w", r, 5.0);
  EXPECT_EQ(load_interval_curves(c, run).size(), 2u);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM interval_samples"), 2 * 3);
}

TEST(DbMigrations, NewerSchemaIsRefused) {
  TempDb db;
  Connection c = db.open();
  c.exec("PRAGMA user_version = " + std::to_string(latest_schema_version() + 1));
  EXPECT_THROW(migrate(c), DbError);
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM sqlite_schema"), 0);
}

TEST(DbMigrations, FailureClassTableMatchesTheEnum) {
  TempDb db;
  Connection c = db.open_migrated();
  std::set<std::string> in_db;
  Statement s = c.prepare("SELECT name, retryable_default FROM failure_classes");
  while (s.step()) {
    in_db.insert(s.column_text(0));
    const auto f = parse_failure_class(s.column_text(0));
    ASSERT_TRUE(f.has_value()) << s.column_text(0);
    EXPECT_EQ(s.column_int(1) == 1, default_retryable(*f)) << s.column_text(0);
  }
  EXPECT_EQ(in_db, std::set<std::string>(kFailureClassNames.begin(), kFailureClassNames.end()));
}

TEST(DbMigrations, ConstraintsRejectBadRows) {
  TempDb db;
  Connection c = db.open_migrated();
  c.exec("INSERT INTO sweeps (name, spec_json, spec_sha, created_at) VALUES ('s', '{}', 'x', 0)");
  const std::string ins = "INSERT INTO jobs (sweep_id, case_key, params_json, seed, created_at, state";
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 1, 0, 'bogus')"), DbError);           // state CHECK
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{', 1, 0, 'queued')"), DbError);           // json_valid
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 'one', 0, 'queued')"), DbError);      // STRICT type
  EXPECT_THROW(c.exec(ins + ") VALUES (2, 'k', '{}', 1, 0, 'queued')"), DbError);          // FK sweep
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 1, 0, 'running')"), DbError);         // running needs a lease
  EXPECT_THROW(c.exec(ins + ", failure_class) VALUES (1, 'k', '{}', 1, 0, 'failed', 'nope')"), DbError);  // FK class
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 1, 0, 'failed')"), DbError);          // failed needs a class
  EXPECT_NO_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 1, 0, 'queued')"));
  EXPECT_THROW(c.exec(ins + ") VALUES (1, 'k', '{}', 1, 0, 'queued')"), DbError);          // UNIQUE(sweep, key)
}

}  // namespace
}  // namespace sievebench::db
