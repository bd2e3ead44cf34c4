#include "jobs/execution/slurm/case_file_names.h"

#include <gtest/gtest.h>

namespace sievebench::jobs::slurm {
namespace {

TEST(SlurmCaseFileNames, NamesFollowKeyAndAttempt) {
  EXPECT_EQ(result_file_name("ab12", 2), "ab12.2.json");
  EXPECT_EQ(done_file_name("ab12", 2), "ab12.2.done");
  EXPECT_EQ(failure_file_name("ab12", 2), "ab12.2.failed");
}

TEST(SlurmCaseFileNames, RejectsKeysThatAreNotSafeFileNames) {
  EXPECT_THROW(validate_case_identity("", 1), std::invalid_argument);
  EXPECT_THROW(validate_case_identity("../etc", 1), std::invalid_argument);
  EXPECT_THROW(validate_case_identity("a.b", 1), std::invalid_argument);
  EXPECT_THROW(validate_case_identity(std::string(129, 'a'), 1), std::invalid_argument);
  EXPECT_THROW(validate_case_identity("ab", 0), std::invalid_argument);
  EXPECT_NO_THROW(validate_case_identity(std::string(64, 'f'), 1));
  EXPECT_NO_THROW(validate_case_identity("G1_seed-3", 7));
}

}  // namespace
}  // namespace sievebench::jobs::slurm
