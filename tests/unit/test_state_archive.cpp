// Checkpoint state (dem/state_archive.h): a system saved in the middle of a run and loaded into a
// freshly built one continues bit-identically; damaged files are refused with a clear message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dem/bonds.h"
#include "dem/breakage.h"
#include "dem/state_archive.h"
#include "dem/system.h"
#include "tests/unit/box_fixtures.h"

using namespace demfe::dem;

namespace {

// A settling, compressed box of 125 grains with bonds between touching grains and a release
// running: every kind of kernel state (contact and wall histories, bonds, releases, energy).
System make_system() {
  Material g;
  g.friction = 0.5;
  Material w = g;
  w.friction = 0.3;
  KernelSettings s;
  s.local_damping = 0.3;
  s.track_energy = true;
  s.gravity = Vec3(0, 0, -9.81);
  return System({g, w}, HertzMindlin{}, s);
}

void fill(System& sys) {
  const int n = 5;
  const double sp = 1.98e-3;
  fixtures::add_jittered_lattice(sys, n, sp, 1e-3, 0.03e-3, 0.05, 11);
  fixtures::add_box_walls(sys, n * sp, 0.05, 1);
  Rng brng(5);
  sys.bonds().install_within_gap(sys.particles(), 0.0, fixtures::weibull_parallel_bonds(2e6), brng);
  sys.release_overlap(sys.particles().global_id[0], sys.particles().global_id[1], 1e-5, 5000);
  sys.update_time_step();
}

void run_steps(System& sys, int n) {
  for (int k = 0; k < n; ++k) {
    sys.update_time_step_if_due();
    sys.update_neighbours();
    sys.compute_forces();
    sys.compute_bond_forces();
    sys.integrate();
    sys.move_walls();
  }
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("demfe_test_" + name)).string();
}

}  // namespace

TEST(StateArchive, ValuesVectorsStringsAndEnginesRoundTripExactly) {
  StateWriter out;
  out.section("test");
  out.put(0.1 + 0.2);
  out.put(std::vector<Vec3>{Vec3(1.0 / 3.0, -2.0, 1e-300), Vec3::Zero()});
  out.put(std::vector<std::string>{"a,b", "", "line\nbreak"});
  out.put(true);
  Rng rng(42);
  rng.discard(1000);
  out.put_rng(rng);
  StateReader in(out.bytes());
  in.section("test");
  EXPECT_EQ(in.get<double>(), 0.1 + 0.2);
  const auto v = in.get<std::vector<Vec3>>();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], Vec3(1.0 / 3.0, -2.0, 1e-300));
  EXPECT_EQ(in.get<std::vector<std::string>>(), (std::vector<std::string>{"a,b", "", "line\nbreak"}));
  EXPECT_TRUE(in.get<bool>());
  Rng back;
  in.get_rng(back);
  EXPECT_EQ(back(), rng());  // the engine continues where it was
  EXPECT_TRUE(in.at_end());
}

TEST(StateArchive, WrongSectionAndShortDataAreRefusedByName) {
  StateWriter out;
  out.section("particles");
  out.put(std::vector<double>(10, 1.0));
  StateReader wrong(out.bytes());
  try {
    wrong.section("bonds");
    FAIL() << "no error for a wrong section";
  } catch (const StateError& e) {
    EXPECT_NE(std::string(e.what()).find("'bonds' expected, found 'particles'"), std::string::npos) << e.what();
  }
  // Cut in the middle of the vector: the count no longer fits in what is left.
  StateReader cut(out.bytes().substr(0, out.bytes().size() - 20));
  cut.section("particles");
  EXPECT_THROW(cut.get<std::vector<double>>(), StateError);
}

TEST(StateFile, TruncatedCorruptAndForeignFilesAreRefused) {
  StateWriter out;
  out.section("x");
  out.put(std::vector<double>(100, 2.5));
  const std::string path = temp_path("state.bin");
  state_file::write(path, out);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  StateReader ok = state_file::read(path);
  ok.section("x");
  EXPECT_EQ(ok.get<std::vector<double>>().size(), 100u);

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto expect_refused = [&](const std::string& content, const std::string& words) {
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f << content;
    }
    try {
      state_file::read(path);
      FAIL() << "no error for a file that should say '" << words << "'";
    } catch (const StateError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_refused(bytes.substr(0, bytes.size() - 8), "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() - 3] ^= 0x10;
  expect_refused(flipped, "corrupt");
  expect_refused("subsection Scene\nend\n", "not a demfe checkpoint");
  std::remove(path.c_str());
  EXPECT_THROW(state_file::read(path), StateError);
}

TEST(StateFile, UnwritableDirectoryIsReportedNotIgnored) {
  StateWriter out;
  out.put(1.0);
  EXPECT_THROW(state_file::write("/proc/demfe_no_such_dir/checkpoint.bin", out), StateError);
}

TEST(SystemState, LoadedSystemContinuesBitIdentically) {
  System a = make_system();
  fill(a);
  ASSERT_GT(a.bonds().size(), 50u);
  run_steps(a, 1500);
  StateWriter out;
  a.save(out);
  System b = make_system();  // built like the scene builds it, without particles
  StateReader in(out.bytes());
  b.load(in);
  EXPECT_TRUE(in.at_end());
  run_steps(a, 1500);
  run_steps(b, 1500);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.time_step(), b.time_step());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().position[i], b.particles().position[i]) << i;
    EXPECT_EQ(a.particles().angular_velocity[i], b.particles().angular_velocity[i]) << i;
  }
  EXPECT_EQ(a.walls().planes[1].force, b.walls().planes[1].force);
  EXPECT_EQ(a.bonds().size(), b.bonds().size());
  EXPECT_EQ(a.bonds().failed_count(), b.bonds().failed_count());
  EXPECT_EQ(a.energy().balance(), b.energy().balance());
  EXPECT_EQ(a.neighbour_rebuilds(), b.neighbour_rebuilds());
}

TEST(SystemState, CheckpointOfAnotherSceneIsRefused) {
  System a = make_system();
  fill(a);
  StateWriter out;
  a.save(out);
  Material only;
  System other({only}, LinearSpring{}, KernelSettings{});
  StateReader in(out.bytes());
  EXPECT_THROW(other.load(in), StateError);
}

TEST(BreakageState, RandomEngineAndTotalsContinue) {
  BreakageSettings bs;
  BreakageModel a(bs, 9);
  for (int k = 0; k < 10; ++k) a.rng()();
  a.set_strength_factor(0.8);
  StateWriter out;
  a.save(out);
  BreakageModel b(bs, 1);
  StateReader in(out.bytes());
  b.load(in);
  EXPECT_EQ(b.strength_factor(), 0.8);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(a.rng()(), b.rng()());
}
