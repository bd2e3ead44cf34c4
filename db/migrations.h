// Versioned schema migrations: an ordered list of SQL scripts; PRAGMA user_version = number of
// scripts applied. The whole schema (tables, indexes, views) is defined in migrations.cpp.
#pragma once

#include <string_view>
#include <vector>

#include "db/sqlite.h"

namespace sievebench::db {

// The migration scripts in order; script i brings the schema from version i to i + 1.
const std::vector<std::string_view>& migration_scripts();

// Schema version this build writes (= migration_scripts().size()).
int latest_schema_version();

// PRAGMA user_version of the connected database (0 for a fresh file).
int schema_version(Connection& c);

// Applies the missing migrations, each in its own BEGIN IMMEDIATE transaction together with the
// user_version bump; idempotent. Returns the resulting version. Throws DbError if the file carries a
// newer version than this build knows (refuses to touch it).
int migrate(Connection& c);

}  // namespace sievebench::db
