// The demfe command line: every kind of bad input gives one clear line and exit code 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/cli.h"

using demfe::apps::run_cli;

namespace {

struct Result {
  int code;
  std::string out, err;
};

Result cli(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

std::string data(const std::string& f) { return std::string(DEMFE_TEST_DATA) + "/" + f; }

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST(Cli, PrintParametersListsEveryEntryWithUnitAndDefault) {
  const Result r = cli({"--print-parameters"});
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"subsection Specimen", "particle diameter", "[m]", "subsection Numerics",
                        "local damping", "subsection Contact law", "Hertz-Mindlin", "[Pa]",
                        "subsection Bonds", "subsection Breakage", "lateral boundary"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  // Every documentation string states a unit or says it is dimensionless / a choice.
  EXPECT_NE(r.out.find("set local damping"), std::string::npos);
}

TEST(Cli, CheckAcceptsAValidScene) {
  const Result r = cli({"check", data("tiny.prm")});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Active effects"), std::string::npos);
  EXPECT_NE(r.out.find("Numerical checks"), std::string::npos);
  EXPECT_NE(r.out.find("particles           20"), std::string::npos) << r.out;
}

TEST(Cli, UnknownParameterNamesFileLineAndEntry) {
  const Result r = cli({"check", data("unknown_parameter.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("unknown_parameter.prm:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("partcle diameter"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Specimen"), std::string::npos) << r.err;
}

TEST(Cli, WrongTypeNamesValueAndPattern) {
  const Result r = cli({"check", data("wrong_type.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("wrong_type.prm:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("two millimetres"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("particle diameter"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Double"), std::string::npos) << r.err;
}

TEST(Cli, OutOfRangeNamesTheAllowedRange) {
  const Result r = cli({"check", data("out_of_range.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("out_of_range.prm:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1.5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.99"), std::string::npos) << r.err;
}

TEST(Cli, MissingFile) {
  const Result r = cli({"check", data("does_not_exist.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("does_not_exist.prm: no such scene file"), std::string::npos) << r.err;
}

TEST(Cli, LateralBoundaryOutsideItsProcedureIsRefused) {
  const Result r = cli({"check", data("membrane_outside_triaxial.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("Container/lateral boundary = 'bonded-ball membrane' with Scene/procedure = 'platen compression'"),
            std::string::npos) << r.err;
  const Result m = cli({"check", data("tiny.prm"), "--set", "Container/lateral boundary=fe membrane"});
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.err.find("fe membrane"), std::string::npos) << m.err;
}

TEST(Cli, CrushingAndCreepCombinationsAreChecked) {
  // tiny.prm is a lattice under platen compression: crushing is accepted there.
  const Result ok = cli({"check", data("tiny.prm"), "--set", "Breakage/model=octahedral shear stress"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("q >= strength; weibull strengths, m = 3.3"), std::string::npos) << ok.out;
  const Result creep_alone = cli({"check", data("tiny.prm"), "--set", "Creep/model=time-dependent strength"});
  EXPECT_EQ(creep_alone.code, 2);
  EXPECT_NE(creep_alone.err.find("Creep/model = 'time-dependent strength' with Scene/procedure = 'platen compression'"),
            std::string::npos) << creep_alone.err;
  const Result no_breakage = cli({"check", data("tiny.prm"), "--set", "Creep/model=time-dependent strength", "--set",
                                  "Scene/procedure=creep", "--set", "Container/lateral boundary=rigid cylinder"});
  EXPECT_EQ(no_breakage.code, 2);
  EXPECT_NE(no_breakage.err.find("needs Breakage/model = 'octahedral shear stress'"), std::string::npos)
      << no_breakage.err;
  const Result fractions = cli({"check", data("tiny.prm"), "--set", "Breakage/fragments=5"});
  EXPECT_EQ(fractions.code, 2);
  EXPECT_NE(fractions.err.find("fragments"), std::string::npos) << fractions.err;
}

TEST(Cli, OedometerOvershootLimitInsideTheStageBandIsRefused) {
  // A limit at or below 1 + stress tolerance would stop every stage on its target.
  const std::vector<std::string> oedometer = {"check", data("tiny.prm"), "--set", "Scene/procedure=oedometer",
                                              "--set", "Container/lateral boundary=rigid cylinder"};
  auto with = [&](const std::string& limit) {
    std::vector<std::string> args = oedometer;
    args.insert(args.end(), {"--set", "Oedometer/stress overshoot limit=" + limit});
    return cli(args);
  };
  EXPECT_EQ(with("0").code, 0);
  EXPECT_EQ(with("1.02").code, 0);
  const Result inside = with("1.005");
  EXPECT_EQ(inside.code, 2);
  EXPECT_NE(inside.err.find("Oedometer/stress overshoot limit = 1.005 would stop a stage on its target: use 0 (no "
                            "limit) or a value above 1 + Oedometer/stress tolerance = 1.01"),
            std::string::npos)
      << inside.err;
  EXPECT_EQ(lines(inside.err), 1) << inside.err;
}

TEST(Cli, SetOverridesAreValidatedLikeTheFile) {
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--set", "Specimen/particle count=30"}).code, 0);
  const Result bad = cli({"check", data("tiny.prm"), "--set", "Specimen/particle count=-3"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("Specimen/particle count=-3"), std::string::npos) << bad.err;
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--set", "Specimen/no such entry=1"}).code, 2);
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--set", "Nowhere/x=1"}).code, 2);
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--set", "novalue"}).code, 2);
}

TEST(Cli, BadCommandLines) {
  EXPECT_EQ(cli({}).code, 2);
  EXPECT_EQ(cli({"fly", data("tiny.prm")}).code, 2);
  EXPECT_EQ(cli({"run"}).code, 2);
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--bogus"}).code, 2);
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--set"}).code, 2);
  EXPECT_EQ(cli({"--help"}).code, 0);
}

TEST(Cli, BadPackingFileNamesTheLine) {
  const Result r = cli({"check", data("bad_packing.prm")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_packing.csv:3"), std::string::npos) << r.err;
}

TEST(Cli, PackingFileIsLoaded) {
  const Result r = cli({"check", data("packing.prm")});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("particles           3"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesTheRunDirectory) {
  const std::string dir = "cli_run_tiny";
  std::filesystem::remove_all(dir);
  const Result r = cli({"run", data("tiny.prm"), "--output", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"scene.prm", "log.txt", "history.csv", "summary.json", "particles.pvd",
                        "particles_000000.vtu", "particles_000001.vtu"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / f)) << f;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".tmp") << "temporary file left: " << e.path();
  std::ifstream summary(std::filesystem::path(dir) / "summary.json");
  std::stringstream s;
  s << summary.rdbuf();
  EXPECT_NE(s.str().find("\"status\": \"completed\""), std::string::npos);
  EXPECT_NE(s.str().find("\"bond_forces\": 0"), std::string::npos);  // inactive phase costs 0
  // The resolved parameter file is itself a valid scene.
  EXPECT_EQ(cli({"check", (std::filesystem::path(dir) / "scene.prm").string()}).code, 0);
}

TEST(Cli, DestructuringFitsACementedRunAgainstAnUncementedOne) {
  // Stage files of an exact Liu–Carter line (beta = 0.8 from a yield at 4 MPa), copied to a
  // scratch run directory because the command writes destructuring.json there.
  const auto dir = std::filesystem::temp_directory_path() / "demfe_cli_destructuring";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(data("destructuring/cemented/stages.csv"), dir / "stages.csv");
  const Result r = cli({"destructuring", dir.string(), data("destructuring/uncemented")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("beta"), std::string::npos) << r.out;
  std::ifstream in(dir / "destructuring.json");
  std::stringstream js;
  js << in.rdbuf();
  const std::string text = js.str();
  const auto at = text.find("\"beta\": ");
  ASSERT_NE(at, std::string::npos) << text;
  // The yield stress comes from the bent-line fit of the cemented curve (not exactly the 4 MPa
  // of the data: the post-yield curve is not straight in log e–log sigma), which moves beta a
  // little from the 0.8 it would be at the exact yield.
  const double beta = std::stod(text.substr(at + 8));
  EXPECT_NEAR(beta, 0.8, 0.15);
  const Result missing = cli({"destructuring", dir.string(), (dir / "nowhere").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("stages.csv: cannot be read"), std::string::npos) << missing.err;
  EXPECT_EQ(cli({"destructuring", dir.string()}).code, 2);
  std::filesystem::remove_all(dir);
}

TEST(Cli, BondSettingsAreChecked) {
  const Result ok = cli({"check", data("tiny.prm"), "--set", "Bonds/model=parallel"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("parallel, diameter 0.002 m, k_n = 1.5e+13 Pa/m"), std::string::npos) << ok.out;
  const Result rounds = cli({"check", data("tiny.prm"), "--set", "Bonds/model=parallel", "--set",
                             "Bonds/check mode=breakage rounds"});
  EXPECT_EQ(rounds.code, 2);
  EXPECT_NE(rounds.err.find("Bonds/check mode = 'breakage rounds' needs the breakage rounds"), std::string::npos)
      << rounds.err;
  const Result proximity = cli({"check", data("tiny.prm"), "--set", "Bonds/model=contact", "--set",
                                "Bonds/installation=proximity"});
  EXPECT_EQ(proximity.code, 2);
  EXPECT_NE(proximity.err.find("needs Bonds/bonds per particle > 0 or Bonds/gap > 0 m"), std::string::npos)
      << proximity.err;
  const Result zero = cli({"check", data("tiny.prm"), "--set", "Bonds/model=parallel", "--set",
                           "Bonds/normal strength=0"});
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("bond normal strength = 0 Pa: expected > 0"), std::string::npos) << zero.err;
}

namespace {
std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// history.csv without its wall-clock column (wall_s, the third), the rest byte for byte.
std::string history_without_wall(const std::filesystem::path& dir) {
  std::istringstream in(read_text(dir / "history.csv"));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const auto a = line.find(',', line.find(',') + 1), b = line.find(',', a + 1);
    out += line.substr(0, a) + line.substr(b) + "\n";
  }
  return out;
}
}  // namespace

TEST(Cli, ResumeContinuesFromTheLastCheckpointToTheSameEnd) {
  // A run that stopped after its last checkpoint (as if killed there) is resumed: the steps after
  // the checkpoint are done again and the history ends exactly as it did.
  const std::string dir = "cli_resume_tiny";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(cli({"run", data("tiny.prm"), "--output", dir, "--set", "Output/checkpoint interval=40", "--set",
                 "Output/history interval=10"})
                .code,
            0);
  ASSERT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / "checkpoint.bin"));
  const std::string first = history_without_wall(dir);
  const Result r = cli({"resume", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(history_without_wall(dir), first);
  const std::string log = read_text(std::filesystem::path(dir) / "log.txt");
  EXPECT_NE(log.find("demfe run of"), std::string::npos) << "the log of the first run is kept";
  EXPECT_NE(log.find("resumed at step"), std::string::npos) << log;
}

TEST(Cli, ResumeErrorsNameTheRunDirectoryAndTheDefect) {
  Result r = cli({"resume", "no_such_run_dir"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no_such_run_dir: not a run directory (no scene.prm)"), std::string::npos) << r.err;
  r = cli({"resume"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("resume needs one run directory"), std::string::npos) << r.err;

  const std::string dir = "cli_resume_corrupt";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(cli({"run", data("tiny.prm"), "--output", dir, "--set", "Output/checkpoint interval=40"}).code, 0);
  const auto cp = std::filesystem::path(dir) / "checkpoint.bin";
  std::filesystem::resize_file(cp, std::filesystem::file_size(cp) - 100);
  r = cli({"resume", dir});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot resume " + dir), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
}

TEST(Cli, UnstableRunIsStoppedByAGuardKeepingTheLastGoodCheckpoint) {
  // A fixed step 100 times the critical one: the motion runs away within a few steps, a guard
  // stops the run naming step, particle and knob, and the checkpoint before it stays intact.
  const std::string dir = "cli_guard_unstable";
  std::filesystem::remove_all(dir);
  const Result r = cli({"run", data("tiny.prm"), "--output", dir, "--set", "Numerics/fixed time step=2e-5", "--set",
                        "Output/checkpoint interval=20", "--set", "Numerics/guard interval=1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("stability guard: runaway motion at step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Numerics/fixed time step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("last good checkpoint"), std::string::npos) << r.err;
  EXPECT_NE(read_text(std::filesystem::path(dir) / "summary.json").find("\"status\": \"failed\""), std::string::npos);
  // The kept checkpoint is readable and holds a state from before the failure.
  EXPECT_EQ(cli({"resume", dir}).code, 1);  // resuming repeats the same instability, reported again
  // No row of the runaway state reached history.csv: the kinetic energy (7th column) of every
  // row is finite and small (20 grains of 2 mm settling: far below 1 mJ).
  std::istringstream hist(read_text(std::filesystem::path(dir) / "history.csv"));
  std::string line;
  std::getline(hist, line);
  int rows = 0;
  while (std::getline(hist, line)) {
    std::istringstream cells(line);
    std::string cell;
    for (int k = 0; k < 7; ++k) std::getline(cells, cell, ',');
    const double kinetic = std::stod(cell);
    EXPECT_TRUE(std::isfinite(kinetic) && kinetic < 1e-3) << line;
    ++rows;
  }
  EXPECT_GT(rows, 0);
}

TEST(Cli, SubnormalValueIsAnInputErrorNotACrash) {
  // Found by the fuzzer: 1e-320 matches the pattern Double(0) but does not convert to a normal
  // double; it must be reported on one line as an input error naming the entry.
  const Result r = cli({"check", data("tiny.prm"), "--set", "Numerics/gravity=1e-320"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("<1e-320> for entry <gravity>"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
}

TEST(Cli, FullDiskForCheckpointsIsAWarningNotALostRun) {
  // checkpoint.bin.tmp points at /dev/full: every checkpoint write fails with "no space left".
  // The run reports it in the log, keeps its state in memory and completes.
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string dir = "cli_full_disk";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::create_symlink("/dev/full", std::filesystem::path(dir) / "checkpoint.bin.tmp");
  const Result r = cli({"run", data("tiny.prm"), "--output", dir, "--set", "Output/checkpoint interval=40"});
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string log = read_text(std::filesystem::path(dir) / "log.txt");
  EXPECT_NE(log.find("warning: checkpoint not written: cannot write checkpoint file"), std::string::npos) << log;
  EXPECT_NE(log.find("(disk full?)"), std::string::npos) << log;
  EXPECT_NE(read_text(std::filesystem::path(dir) / "summary.json").find("\"status\": \"completed\""), std::string::npos);
}

TEST(Cli, ResumeWithAChangedKnobContinuesFromTheLastCheckpoint) {
  // The remedy a guard suggests is applied to the kept checkpoint: here a run is resumed from its
  // last checkpoint with more damping, a tighter guard and a thread count (a run may move to
  // another machine); the new values are logged and stored in scene.prm, and entries that shape
  // the saved state are refused.
  const std::string dir = "cli_resume_knob";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(cli({"run", data("tiny.prm"), "--output", dir, "--set", "Output/checkpoint interval=40"}).code, 0);
  Result r = cli({"resume", dir, "--set", "Numerics/local damping=0.9", "--set", "Numerics/guard overlap=0.4",
                  "--set", "Numerics/density scaling step=1e-6", "--set", "Scene/threads=1"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string log = read_text(std::filesystem::path(dir) / "log.txt");
  EXPECT_NE(log.find("resumed with changed settings: Numerics/local damping=0.9, Numerics/guard overlap=0.4, "
                     "Numerics/density scaling step=1e-6, Scene/threads=1"),
            std::string::npos)
      << log;
  // The step follows the new density scaling target from the resume on.
  EXPECT_NE(read_text(std::filesystem::path(dir) / "summary.json").find("\"dt_s\": 1e-06"), std::string::npos);
  const std::string prm = read_text(std::filesystem::path(dir) / "scene.prm");
  EXPECT_EQ(prm.rfind("# demfe scene file: ", 0), 0u) << "scene.prm keeps the origin of the scene";
  const auto at = prm.find("set local damping");
  ASSERT_NE(at, std::string::npos);
  const std::string line = prm.substr(at, prm.find('\n', at) - at);
  EXPECT_NE(line.find("= 0.9"), std::string::npos) << line;
  // Entries that shape the checkpointed state cannot change.
  r = cli({"resume", dir, "--set", "Specimen/particle count=50"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--set 'Specimen/particle count=50' on resume: only these entries can change"),
            std::string::npos)
      << r.err;
  r = cli({"resume", dir, "--output", "x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not '--output'"), std::string::npos) << r.err;
}

// An accuracy preset (--preset) is a partial parameter file read over the scene: its entries
// replace the scene's, --set entries replace the preset's; a name that is neither a file nor a
// shipped preset is refused with the list of shipped presets.
TEST(Cli, PresetReplacesTheSceneAndSetReplacesThePreset) {
  const Result plain = cli({"check", data("tiny.prm")});
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_NE(plain.out.find("= 0.8 x PFC estimate"), std::string::npos) << plain.out;
  const Result preset = cli({"check", data("tiny.prm"), "--preset", data("preset_half_step.prm")});
  ASSERT_EQ(preset.code, 0) << preset.err;
  EXPECT_NE(preset.out.find("preset " + data("preset_half_step.prm")), std::string::npos) << preset.out;
  EXPECT_NE(preset.out.find("= 0.4 x PFC estimate"), std::string::npos) << preset.out;
  EXPECT_NE(preset.out.find("alpha = 0.5"), std::string::npos) << preset.out;
  const Result both = cli({"check", data("tiny.prm"), "--preset", data("preset_half_step.prm"), "--set",
                           "Numerics/time step safety=0.2"});
  ASSERT_EQ(both.code, 0) << both.err;
  EXPECT_NE(both.out.find("= 0.2 x PFC estimate"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("alpha = 0.5"), std::string::npos) << both.out;

  const Result unknown = cli({"check", data("tiny.prm"), "--preset", "fastest"});
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("--preset fastest: no such preset; shipped presets: production, quick_look, reference"),
            std::string::npos)
      << unknown.err;
  const Result missing = cli({"check", data("tiny.prm"), "--preset", data("no_such_preset.prm")});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no such preset file"), std::string::npos) << missing.err;
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--preset", "reference", "--preset", "production"}).code, 2);
  EXPECT_EQ(cli({"check", data("tiny.prm"), "--preset"}).code, 2);
}

// A packing written under load has grains overlapping the cylinder and the bottom platen by a
// contact's overlap: it loads. An overlap beyond Numerics/guard overlap (0.5 of the radius) is
// a grain outside the container and is refused, naming the particle and the limit.
TEST(Cli, PackingFileAcceptsContactOverlapsAndRefusesGrainsOutside) {
  const auto packing_with = [](const std::string& name, const std::string& line) {
    const std::string path = (std::filesystem::temp_directory_path() / name).string();
    std::ofstream(path) << "x_m,y_m,z_m,r_m\n0,0,0.001,0.001\n" << line << "\n";
    return path;
  };
  // Container diameter 0.01 m: a grain of r = 1 mm centred at x = 4.01 mm overlaps the wall by
  // 0.01 mm (1 % of r), one at z = 0.99 mm the platen by 0.01 mm.
  const std::string touching = packing_with("demfe_packing_touching.csv", "0.00401,0,0.00099,0.001");
  const Result ok = cli({"check", data("packing.prm"), "--set", "Specimen/packing file=" + touching});
  EXPECT_EQ(ok.code, 0) << ok.err;
  const std::string outside = packing_with("demfe_packing_outside.csv", "0.0046,0,0.003,0.001");
  const Result wall = cli({"check", data("packing.prm"), "--set", "Specimen/packing file=" + outside});
  EXPECT_EQ(wall.code, 2);
  EXPECT_NE(wall.err.find("lies outside Container/diameter = 0.01 (by 0.0006 m; an overlap of up to "
                          "Numerics/guard overlap = 0.5 of the radius is accepted)"),
            std::string::npos)
      << wall.err;
  const std::string below = packing_with("demfe_packing_below.csv", "0.002,0,0.0004,0.001");
  const Result platen = cli({"check", data("packing.prm"), "--set", "Specimen/packing file=" + below});
  EXPECT_EQ(platen.code, 2);
  EXPECT_NE(platen.err.find("crosses the bottom platen at z = 0"), std::string::npos) << platen.err;
  // The top platen: the highest grain (z = 1 mm, r = 1 mm) may overlap it by a contact's overlap.
  const Result top_ok = cli({"check", data("packing.prm"), "--set", "Specimen/packing file=" + touching, "--set",
                             "Container/height=0.00199"});
  EXPECT_EQ(top_ok.code, 0) << top_ok.err;
  const Result top_low = cli({"check", data("packing.prm"), "--set", "Specimen/packing file=" + touching, "--set",
                              "Container/height=0.0014"});
  EXPECT_EQ(top_low.code, 2);
  EXPECT_NE(top_low.err.find("is below the top of the specimen"), std::string::npos) << top_low.err;
  for (const auto& f : {touching, outside, below}) std::filesystem::remove(f);
}

// A grading whose grains are larger than the container's solid volume gives no particle: an
// input error, not a crash (found by the fuzz target: minimum diameter = 1e9 m).
TEST(Cli, GradingWithNoParticleIsAnInputError) {
  const Result r = cli({"check", std::string(DEMFE_TEST_DATA) + "/../../apps/scenes/triaxial_rigid_1MPa.prm", "--set",
                        "Specimen/minimum diameter=1e9"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the grading gives no particle"), std::string::npos) << r.err;
}
