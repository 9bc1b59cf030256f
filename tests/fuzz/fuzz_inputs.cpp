// Mutation fuzzer for everything a user hands to demfe: scene files (deal.II parameter syntax,
// our parsing and the scene builder's checks), packing files and size files (issue
// "Robustness", docs/robustness.md "Bad input").
//
//   fuzz_inputs --seconds S [--seed N] [--work DIR] SEED_FILE...
//
// Seeds ending in .prm are scenes; .csv files with the header x_m,y_m,z_m,r_m are packings, with
// d_m size lists (checked through a scene that loads them). Each input is a seed with one to four
// random mutations (numbers replaced by extreme values, lines deleted, duplicated, swapped or
// inserted, bytes flipped, the text cut short) and is checked by `demfe check` in a child process
// with 2 GiB of address space and 20 s of CPU time. The child must finish with exit code 0 (a
// valid scene), 2 (input error) or 1 (run failure), and with a message on stderr unless 0. A
// signal (crash, abort, the CPU limit) or any other outcome is a defect: the input is saved as
// DIR/defect_N.<ext> and the fuzzer exits 1 after the time budget. Exit 0: no defect found.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli.h"

namespace {

namespace fs = std::filesystem;

enum class Kind { scene, packing, sizes };

struct Seed {
  Kind kind;
  std::string text;
  std::string name;
};

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::vector<std::string> split_lines(const std::string& t) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(t);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string t;
  for (const auto& l : lines) t += l + "\n";
  return t;
}

const std::vector<std::string> kValues = {"0", "-1", "1e308", "-1e308", "1e-320", "nan", "inf", "-inf", "2147483648",
                                          "18446744073709551616", "99999999999", "1e9", "0.5", "", "abc", "1,2",
                                          "true", "none", "0x10", "-0", "1e-9", "12345678901234567890"};
const std::vector<std::string> kLines = {"end", "subsection Scene", "subsection Specimen", "subsection Nowhere",
                                         "set = 1", "set particle count = 1e9", "include other.prm",
                                         "set procedure = triaxial", "set lateral boundary = fe membrane",
                                         "set generation = file", "set grading = file", "set model = parallel",
                                         "set model = octahedral shear stress", "set creep times = 1, 0, -1",
                                         "0,0,0,0", "1e308,1e308,1e308,1e308", "nan,0,0,0.001", "-0.001", "d_m",
                                         "x_m,y_m,z_m,r_m", ",,,", "\t\t", "#"};

// One random change to the text.
std::string mutate(std::string text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  std::vector<std::string> lines = split_lines(text);
  switch (pick(8)) {
    case 0: {  // a number (or the value after '=') replaced by an extreme value
      if (lines.empty()) break;
      auto& l = lines[pick(lines.size())];
      const auto eq = l.find('=');
      if (eq != std::string::npos) {
        l = l.substr(0, eq + 1) + " " + kValues[pick(kValues.size())];
      } else {
        const auto comma = l.find(',');
        l = (comma == std::string::npos ? std::string() : l.substr(0, comma + 1)) + kValues[pick(kValues.size())];
      }
      return join(lines);
    }
    case 1:
      if (!lines.empty()) lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
      return join(lines);
    case 2:
      if (!lines.empty()) {
        const std::size_t k = pick(lines.size());
        lines.insert(lines.begin() + static_cast<long>(k), lines[k]);
      }
      return join(lines);
    case 3:
      if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      return join(lines);
    case 4:
      lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), kLines[pick(kLines.size())]);
      return join(lines);
    case 5:
      if (!text.empty()) text[pick(text.size())] = static_cast<char>(pick(256));
      return text;
    case 6:
      text.insert(pick(text.size() + 1), 1, static_cast<char>(pick(256)));
      return text;
    default:
      return text.substr(0, pick(text.size() + 1));
  }
  return text;
}

// A scene that loads the file at `path` as packing or size list.
std::string scene_loading(Kind kind, const fs::path& path) {
  if (kind == Kind::packing)
    return "subsection Specimen\n  set generation = file\n  set packing file = " + path.string() +
           "\nend\nsubsection Container\n  set diameter = 0.01\nend\n";
  return "subsection Specimen\n  set generation = radius expansion\n  set grading = file\n  set sizes file = " +
         path.string() + "\nend\nsubsection Container\n  set diameter = 0.01\n  set height = 0.01\nend\n";
}

// Runs `demfe check` on the input in a child process; returns "" when the outcome is allowed,
// else a description of the defect.
std::string check_in_child(const fs::path& scene, int& code) {
  const pid_t pid = fork();
  if (pid < 0) return "fork failed";
  if (pid == 0) {
    rlimit mem{2ul << 30, 2ul << 30};
    setrlimit(RLIMIT_AS, &mem);
    rlimit cpu{20, 20};
    setrlimit(RLIMIT_CPU, &cpu);
    std::ostringstream out, err;
    const int rc = demfe::apps::run_cli({"check", scene.string()}, out, err);
    if (rc != 0 && err.str().empty()) _exit(3);  // an error without a message
    if (rc != 0 && rc != 1 && rc != 2) _exit(4);
    if (rc == 1) write(scene.parent_path() / "last_run_failure.txt", err.str());
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ")" +
           (sig == SIGXCPU ? ": more than 20 s of CPU for a check" : "");
  }
  code = WEXITSTATUS(status);
  if (code == 3) return "failed without a message";
  if (code == 4 || code > 4) return "unexpected exit code " + std::to_string(code);
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30.0;
  std::uint64_t seed = 1;
  fs::path work = "fuzz_work";
  std::vector<Seed> seeds;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if ((a == "--seconds" || a == "--seed" || a == "--work") && k + 1 < argc) {
      const std::string v = argv[++k];
      if (a == "--seconds") seconds = std::stod(v);
      if (a == "--seed") seed = std::stoull(v);
      if (a == "--work") work = v;
      continue;
    }
    const std::string text = read(a);
    Kind kind = Kind::scene;
    if (a.size() > 4 && a.substr(a.size() - 4) == ".csv") kind = text.rfind("d_m", 0) == 0 ? Kind::sizes : Kind::packing;
    seeds.push_back({kind, text, fs::path(a).filename().string()});
  }
  if (seeds.empty()) {
    std::cerr << "usage: fuzz_inputs --seconds S [--seed N] [--work DIR] SEED_FILE...\n";
    return 2;
  }
  fs::create_directories(work);
  work = fs::absolute(work);
  // Scene seeds name their data files relative to themselves: the data seeds are copied into the
  // work directory, where the mutated scenes are written.
  for (const auto& s : seeds)
    if (s.kind != Kind::scene) write(work / s.name, s.text);
  std::mt19937_64 rng(seed);
  const auto t0 = std::chrono::steady_clock::now();
  std::map<int, std::size_t> outcomes;
  std::size_t inputs = 0, defects = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    const Seed& s = seeds[std::uniform_int_distribution<std::size_t>(0, seeds.size() - 1)(rng)];
    std::string text = s.text;
    const int n = std::uniform_int_distribution<int>(1, 4)(rng);
    for (int m = 0; m < n; ++m) text = mutate(text, rng);
    const std::string ext = s.kind == Kind::scene ? ".prm" : ".csv";
    const fs::path input = work / ("input" + ext);
    write(input, text);
    fs::path scene = input;
    if (s.kind != Kind::scene) {
      scene = work / "loader.prm";
      write(scene, scene_loading(s.kind, input));
    }
    int code = 0;
    const std::string defect = check_in_child(scene, code);
    ++inputs;
    ++outcomes[code];
    if (code == 1 && defect.empty()) {
      // Allowed, but shown: a check should rarely fail other than as an input error.
      const fs::path kept = work / ("run_failure_" + std::to_string(outcomes[1]) + ext);
      write(kept, text);
      std::cout << "run failure from seed " << s.name << " (" << kept.filename().string()
                << "): " << read((work / "last_run_failure.txt").string());
    }
    if (!defect.empty()) {
      const fs::path kept = work / ("defect_" + std::to_string(defects++) + ext);
      write(kept, text);
      std::cout << "defect (" << defect << ") from seed " << s.name << ": input kept as " << kept << "\n";
    }
  }
  std::cout << inputs << " inputs in " << seconds << " s: " << outcomes[0] << " valid, " << outcomes[2]
            << " input errors, " << outcomes[1] << " run failures; " << defects << " defects\n";
  return defects == 0 ? 0 : 1;
}
