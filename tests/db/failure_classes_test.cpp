// The one failure vocabulary (db/records.h kFailureClasses) and the failure_classes table generated
// from it by the failure-vocabulary migration.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "db/migrations.h"
#include "db/records.h"
#include "tests/db/temp_db.h"

namespace sievebench::db {
namespace {

using testing::scalar;
using testing::scalar_text;
using testing::TempDb;

TEST(DbFailureClasses, TableRowsFollowTheEnumAndRoundTrip) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < kFailureClasses.size(); ++i) {
    const FailureClassInfo& f = kFailureClasses[i];
    EXPECT_EQ(static_cast<std::size_t>(f.value), i);
    EXPECT_EQ(to_string(f.value), f.name);
    EXPECT_EQ(parse_failure_class(f.name), f.value);
    EXPECT_EQ(default_retryable(f.value), f.retryable);
    EXPECT_FALSE(f.meaning.empty()) << f.name;
    names.insert(f.name);
  }
  EXPECT_EQ(names.size(), kFailureClasses.size());  // no name twice
  EXPECT_FALSE(parse_failure_class("node_fail").has_value());  // Slurm's states map onto node_failure
  EXPECT_FALSE(parse_failure_class("bogus").has_value());
  // The retry policy both backends follow: input, divergence, user cancellation and time limits are
  // final (a deterministic run without checkpoints would stop at the same limit again).
  for (FailureClass f : {FailureClass::invalid_scene, FailureClass::unstable, FailureClass::timeout,
                         FailureClass::cancelled}) {
    EXPECT_FALSE(default_retryable(f)) << to_string(f);
  }
  for (FailureClass f : {FailureClass::crash, FailureClass::out_of_memory, FailureClass::lease_expired,
                         FailureClass::node_failure, FailureClass::missing_result, FailureClass::error}) {
    EXPECT_TRUE(default_retryable(f)) << to_string(f);
  }
}

TEST(DbFailureClasses, MigratedTableCarriesNameMeaningAndRetryPolicy) {
  TempDb db;
  Connection c = db.open_migrated();
  EXPECT_EQ(scalar(c, "SELECT count(*) FROM failure_classes"), static_cast<std::int64_t>(kFailureClasses.size()));
  for (const FailureClassInfo& f : kFailureClasses) {
    Statement s = c.prepare("SELECT retryable_default, meaning FROM failure_classes WHERE name = ?1");
    s.bind(1, std::string(f.name));
    ASSERT_TRUE(s.step()) << f.name;
    EXPECT_EQ(s.column_int(0) == 1, f.retryable) << f.name;
    EXPECT_EQ(s.column_text(1), std::string(f.meaning)) << f.name;
  }
}

TEST(DbFailureClasses, OlderDatabaseKeepsItsFailuresAndGetsTheTable) {
  TempDb db;
  Connection c = db.open();
  // A database as the three earlier migrations left it, with a job failed as timeout.
  const auto& scripts = migration_scripts();
  ASSERT_GE(scripts.size(), 4u);
  for (std::size_t v = 0; v < 3; ++v) c.exec(scripts[v]);
  c.exec("PRAGMA user_version = 3");
  EXPECT_EQ(scalar(c, "SELECT retryable_default FROM failure_classes WHERE name = 'timeout'"), 1);
  c.exec("INSERT INTO sweeps (name, spec_json, spec_sha, created_at) VALUES ('s', '{}', 'x', 0)");
  c.exec("INSERT INTO jobs (sweep_id, case_key, params_json, seed, state, attempt, failure_class, created_at) "
         "VALUES (1, 'k', '{}', 1, 'failed', 1, 'timeout', 0)");
  EXPECT_EQ(migrate(c), latest_schema_version());
  EXPECT_EQ(scalar(c, "SELECT retryable_default FROM failure_classes WHERE name = 'timeout'"), 0);
  EXPECT_EQ(scalar_text(c, "SELECT meaning FROM failure_classes WHERE name = 'node_failure'"),
            std::string(kFailureClasses[static_cast<std::size_t>(FailureClass::node_failure)].meaning));
  EXPECT_EQ(scalar_text(c, "SELECT failure_class FROM jobs"), "timeout");
  Statement fk = c.prepare("PRAGMA foreign_key_check");
  EXPECT_FALSE(fk.step());
}

}  // namespace
}  // namespace sievebench::db
