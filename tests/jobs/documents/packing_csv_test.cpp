// Packing CSV reader: values, and errors naming line and column.
#include "jobs/documents/packing_csv.h"

#include <gtest/gtest.h>

#include <sstream>

namespace sievebench::jobs {
using solver::ImportedPacking;
namespace {

ImportedPacking parse(const std::string& text) {
  std::istringstream in(text);
  return read_packing_csv(in, "bed.csv");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SolverPackingCsv, ReadsRows) {
  const auto p = parse("id,type,d_m,x_m,y_m,z_m\n1,3,7.0e-03,-2.0e-02,4.2e-3,2.9e-02\n\n2,1,3e-3,0,0,0.01\r\n");
  ASSERT_EQ(p.particles.size(), 2u);
  EXPECT_EQ(p.source, "bed.csv");
  EXPECT_EQ(p.particles[0].id, 1);
  EXPECT_EQ(p.particles[0].size_class, 2);
  EXPECT_DOUBLE_EQ(p.particles[0].diameter_m, 7.0e-3);
  EXPECT_DOUBLE_EQ(p.particles[0].x_m, -2.0e-2);
  EXPECT_DOUBLE_EQ(p.particles[0].z_m, 2.9e-2);
  EXPECT_EQ(p.particles[1].size_class, 0);
  EXPECT_DOUBLE_EQ(p.particles[1].z_m, 0.01);
}

TEST(SolverPackingCsv, ErrorsNameLineAndColumn) {
  const std::string h = "id,type,d_m,x_m,y_m,z_m\n";
  EXPECT_EQ(error_of(h + "1,1,3e-3,0,0,0.01\n2,1,3e-3,abc,0,0.01\n"),
            "bed.csv:3: column 'x_m': expected a number");
  EXPECT_EQ(error_of(h + "1,1,3e-3,0,0\n"), "bed.csv:2: column 'z_m': expected 6 columns, got 5");
  EXPECT_EQ(error_of(h + "1,0,3e-3,0,0,0\n"), "bed.csv:2: column 'type': type must be a 1-based class index");
  EXPECT_EQ(error_of(h + "1,1,-3e-3,0,0,0\n"), "bed.csv:2: column 'd_m': diameter must be > 0");
  EXPECT_EQ(error_of(h + "1,1,3e-3,0,0,0\n1,1,3e-3,0,0,0\n"), "bed.csv:3: column 'id': duplicate id 1");
  EXPECT_EQ(error_of(h + "1.5,1,3e-3,0,0,0\n"), "bed.csv:2: column 'id': expected an integer");
  EXPECT_EQ(error_of(h + "1,1,3e-3,0,0,nan\n"), "bed.csv:2: column 'z_m': value is not finite");
  EXPECT_EQ(error_of(h + "1,1,3e-3,0,0,0,7\n"), "bed.csv:2: column 'z_m': expected 6 columns, got 7");
}

// Quoted fields (RFC 4180), a byte-order mark and spaces around fields are accepted.
TEST(SolverPackingCsv, AcceptsQuotedFields) {
  const auto p = parse("\xEF\xBB\xBF\"id\",type,d_m,x_m,y_m,z_m\n \"7\" , 2,\"3e-3\",0,0,0.01\n");
  ASSERT_EQ(p.particles.size(), 1u);
  EXPECT_EQ(p.particles[0].id, 7);
  EXPECT_EQ(p.particles[0].size_class, 1);
  EXPECT_EQ(p.particles[0].diameter_m, 3e-3);
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m\n\"1\"x,1,3e-3,0,0,0\n"), "bed.csv:2: text after a closing quote");
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m\n1,1,3e-3,0,0,\"0\n"),
            "bed.csv:2: unterminated quoted field (opened on this line)");
}

TEST(SolverPackingCsv, HeaderRequired) {
  EXPECT_EQ(error_of("1,1,3e-3,0,0,0\n"), "bed.csv:1: expected the header 'id,type,d_m,x_m,y_m,z_m'");
  EXPECT_EQ(error_of("id,type,d,x,y,z\n"), "bed.csv:1: expected the header 'id,type,d_m,x_m,y_m,z_m'");
  EXPECT_NE(error_of("").find("missing header"), std::string::npos);
}

// Any readable file can be named as a packing: the error names file, line and what was expected but
// never quotes a line that is not ours (here a password-file line, a bad row, a bad field).
TEST(SolverPackingCsv, ErrorsNeverQuoteTheFile) {
  const std::string secret = "root:$6$s3cr3tHash:19000:0:99999:7:::";
  for (const std::string& text : {secret + "\n", "id,type,d_m,x_m,y_m,z_m\n" + secret + "\n",
                                   "id,type,d_m,x_m,y_m,z_m\n1,1,3e-3,0,0," + secret + "\n",
                                   "id,type,d_m,x_m,y_m,z_m\n" + secret + ",1,3e-3,0,0,0\n"}) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find("bed.csv:"), std::string::npos) << e;
    EXPECT_EQ(e.find("s3cr3t"), std::string::npos) << e;
    EXPECT_EQ(e.find("root"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace sievebench::jobs

namespace sievebench::jobs {
namespace {

// Optional groups: orientation, velocity, angular velocity, in any group order.
TEST(SolverPackingCsv, ReadsOrientationAndVelocityColumns) {
  const auto p = parse(
      "id,type,d_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,wx_rad_s,wy_rad_s,wz_rad_s\n"
      "4,2,3e-3,0.001,0.002,0.01,0.5,-0.25,-1,0.5,0.5,0.5,0.5,10,20,30\n");
  ASSERT_EQ(p.particles.size(), 1u);
  const solver::PlacedParticle& q = p.particles[0];
  EXPECT_EQ(q.vx_m_s, 0.5);
  EXPECT_EQ(q.vy_m_s, -0.25);
  EXPECT_EQ(q.vz_m_s, -1.0);
  EXPECT_EQ(q.qw, 0.5);
  EXPECT_EQ(q.qz, 0.5);
  EXPECT_EQ(q.wx_rad_s, 10.0);
  EXPECT_EQ(q.wz_rad_s, 30.0);
  // Without the groups the defaults stay: identity orientation, at rest.
  const auto plain = parse("id,type,d_m,x_m,y_m,z_m\n1,1,3e-3,0,0,0.01\n");
  EXPECT_EQ(plain.particles[0].qw, 1.0);
  EXPECT_EQ(plain.particles[0].vz_m_s, 0.0);
}

TEST(SolverPackingCsv, IncompleteOrRepeatedGroupsAreHeaderErrors) {
  const std::string expected =
      "bed.csv:1: expected the header 'id,type,d_m,x_m,y_m,z_m' followed only by the complete groups "
      "'qw,qx,qy,qz', 'vx_m_s,vy_m_s,vz_m_s', 'wx_rad_s,wy_rad_s,wz_rad_s'";
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m,qw,qx,qy\n"), expected);
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,vx_m_s,vy_m_s,vz_m_s\n"), expected);
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m,colour\n"), expected);
  // A row shorter than its header names the first missing column.
  EXPECT_EQ(error_of("id,type,d_m,x_m,y_m,z_m,qw,qx,qy,qz\n1,1,3e-3,0,0,0.01,1,0\n"),
            "bed.csv:2: column 'qy': expected 10 columns, got 8");
}

}  // namespace
}  // namespace sievebench::jobs
