// Ad-hoc read-only SQL for users (`sievebench query`), e.g. over the v_* views.
#pragma once

#include <cstddef>
#include <string_view>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Runs exactly one statement on a connection opened with OpenMode::read_only and returns its column
// names and up to max_rows rows (INTEGER -> int64, REAL -> double, TEXT -> string, BLOB -> string of
// bytes, NULL -> monostate). Refused with DbError before execution: a read-write connection, more
// than one statement, or a statement SQLite reports as writing; the connection itself refuses
// writes (SQLITE_OPEN_READONLY, query_only, authorizer without ATTACH and PRAGMA assignments).
QueryResult query_read_only(Connection& ro, std::string_view sql, std::size_t max_rows = 100000);

}  // namespace sievebench::db
