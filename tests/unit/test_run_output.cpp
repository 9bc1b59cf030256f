#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "coupling/run_output.h"

using namespace demfe::coupling;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(RunOutput, AtomicWriteLeavesNoTemporary) {
  write_file_atomically("atomic.txt", "one\n");
  write_file_atomically("atomic.txt", "two\n");
  EXPECT_EQ(slurp("atomic.txt"), "two\n");
  EXPECT_FALSE(std::filesystem::exists("atomic.txt.tmp"));
  EXPECT_THROW(write_file_atomically("no/such/dir/file.txt", "x"), std::runtime_error);
}

TEST(RunOutput, HistoryHasHeaderAndRows) {
  HistoryWriter h("history_test.csv", {"step", "time_s"});
  h.add_row({0, 0.0});
  h.add_row({10, 1.5e-6});
  EXPECT_THROW(h.add_row({1}), std::logic_error);
  h.flush();
  EXPECT_EQ(slurp("history_test.csv"), "step,time_s\n0,0\n10,1.5e-06\n");
}

TEST(RunOutput, JsonStringEscapes) {
  EXPECT_EQ(json_string("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
}

TEST(RunOutput, PvdIndexListsTheSeries) {
  std::filesystem::create_directories("pvd_test");
  VtuSeries s("pvd_test", "particles");
  EXPECT_EQ(std::filesystem::path(s.next_path()).filename(), "particles_000000.vtu");
  s.commit(0.0);
  s.commit(0.5);
  const std::string pvd = slurp("pvd_test/particles.pvd");
  EXPECT_NE(pvd.find("particles_000001.vtu"), std::string::npos);
  EXPECT_NE(pvd.find("timestep=\"0.5\""), std::string::npos);
}
