#include "apps/cli.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "coupling/run_analysis.h"
#include "coupling/scene.h"
#include "coupling/scene_parameters.h"

namespace demfe::apps {

namespace {

using coupling::SceneError;
using dealii::ParameterHandler;

const char* kUsage =
    "usage: demfe run SCENE.prm [--preset NAME|FILE] [--output DIR] [--set \"Section/Sub/name=value\" ...]\n"
    "       demfe check SCENE.prm [--preset NAME|FILE] [--set \"Section/Sub/name=value\" ...]\n"
    "       demfe resume RUN_DIR [--set \"Numerics/name=value\" ...]\n"
    "       demfe destructuring CEMENTED_RUN_DIR UNCEMENTED_RUN_DIR\n"
    "       demfe --print-parameters\n"
    "       demfe --help\n";

// An input error to report on one line with exit code 2.
struct InputError {
  std::string message;
};

std::string collapse_whitespace(const std::string& s) {
  std::string out;
  bool space = false;
  for (const char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
    } else {
      if (space) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

// Subsection path ("A/B") open at `line` (1-based) of a parameter file.
std::string subsection_at(const std::string& file, int line) {
  std::ifstream in(file);
  std::vector<std::string> path;
  std::string text;
  static const std::regex sub(R"(^\s*subsection\s+(.*?)\s*$)");
  static const std::regex end(R"(^\s*end\s*(#.*)?$)");
  for (int k = 1; k < line && std::getline(in, text); ++k) {
    std::smatch m;
    if (std::regex_match(text, m, sub))
      path.push_back(m[1]);
    else if (std::regex_match(text, end) && !path.empty())
      path.pop_back();
  }
  std::string s;
  for (const auto& p : path) s += (s.empty() ? "" : "/") + p;
  return s;
}

// Turns a deal.II ParameterHandler exception into "file:line: [Section] message".
std::string describe(const dealii::ExceptionBase& e, const std::string& file) {
  std::ostringstream info;
  e.print_info(info);
  std::string msg = collapse_whitespace(info.str());
  static const std::regex where(R"(^Line <(\d+)> of file <([^>]*)>:?\s*(.*)$)");
  std::smatch m;
  if (std::regex_match(msg, m, where)) {
    const int line = std::stoi(m[1]);
    const std::string section = subsection_at(file, line);
    return file + ":" + m[1].str() + ": " + (section.empty() ? "" : "in subsection '" + section + "': ") +
           m[3].str();
  }
  return file + ": " + msg;
}

struct Command {
  std::string verb;
  std::string scene;
  std::string output;
  std::string preset;  // accuracy preset: a shipped name or a parameter file
  std::vector<std::string> overrides;
};

Command parse_args(const std::vector<std::string>& args) {
  Command c;
  if (args.empty()) throw InputError{"no command given"};
  c.verb = args[0];
  if (c.verb != "run" && c.verb != "check") throw InputError{"unknown command '" + c.verb + "'"};
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "--output" || a == "--set" || a == "--preset") {
      if (k + 1 >= args.size()) throw InputError{a + " needs a value"};
      if (a == "--output") {
        if (c.verb != "run") throw InputError{"--output is only valid with 'run'"};
        c.output = args[++k];
      } else if (a == "--preset") {
        if (!c.preset.empty()) throw InputError{"more than one --preset given"};
        c.preset = args[++k];
      } else {
        c.overrides.push_back(args[++k]);
      }
    } else if (a.rfind("--", 0) == 0) {
      throw InputError{"unknown option '" + a + "'"};
    } else if (c.scene.empty()) {
      c.scene = a;
    } else {
      throw InputError{"more than one scene file given ('" + c.scene + "' and '" + a + "')"};
    }
  }
  if (c.scene.empty()) throw InputError{"'" + c.verb + "' needs a scene file"};
  return c;
}

// The parameter file of an accuracy preset: a shipped name (apps/presets/NAME.prm) or a path.
std::string preset_file(const std::string& preset) {
  const std::filesystem::path as_given(preset);
  if (preset.find('/') != std::string::npos || as_given.extension() == ".prm") {
    if (!std::filesystem::is_regular_file(as_given)) throw InputError{"--preset " + preset + ": no such preset file"};
    return preset;
  }
  const std::filesystem::path shipped = std::filesystem::path(DEMFE_PRESET_DIR) / (preset + ".prm");
  if (std::filesystem::is_regular_file(shipped)) return shipped.string();
  std::vector<std::string> names;
  if (std::filesystem::is_directory(DEMFE_PRESET_DIR))
    for (const auto& e : std::filesystem::directory_iterator(DEMFE_PRESET_DIR))
      if (e.path().extension() == ".prm") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError{"--preset " + preset + ": no such preset; shipped presets: " + (list.empty() ? "none" : list) +
                   " (or give a parameter file)"};
}

// Applies "Section/Sub/name=value" to the handler.
void apply_override(ParameterHandler& prm, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError{"--set '" + text + "': expected \"Section/Sub/name=value\""};
  std::string path = text.substr(0, eq), value = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '/');) parts.push_back(collapse_whitespace(p));
  value = collapse_whitespace(value);
  const std::string name = parts.back();
  parts.pop_back();
  unsigned entered = 0;
  try {
    for (const auto& p : parts) {
      if (!prm.subsection_path_exists({p})) throw InputError{"--set '" + text + "': no subsection '" + path.substr(0, path.rfind('/')) + "'"};
      prm.enter_subsection(p);
      ++entered;
    }
    prm.set(name, value);
  } catch (const InputError&) {
    for (; entered > 0; --entered) prm.leave_subsection();
    throw;
  } catch (const dealii::ExceptionBase& e) {
    for (; entered > 0; --entered) prm.leave_subsection();
    std::ostringstream info;
    e.print_info(info);
    throw InputError{"--set '" + text + "': " + collapse_whitespace(info.str())};
  }
  for (; entered > 0; --entered) prm.leave_subsection();
}

// First line of a run directory's scene.prm: where the scene came from, so that `demfe resume`
// resolves the scene's relative file names (packing file) as the first run did.
const char* kSceneFileComment = "# demfe scene file: ";

std::string resolved_parameters(const ParameterHandler& prm, const std::string& scene_file) {
  std::ostringstream s;
  s << kSceneFileComment << std::filesystem::absolute(scene_file).string() << '\n';
  prm.print_parameters(s, ParameterHandler::PRM);
  return s.str();
}

// Reads a scene file into `prm` (declared by the caller); syntax errors become InputError.
void read_scene_file(ParameterHandler& prm, const std::string& file) {
  try {
    prm.parse_input(file, "", /*skip_undefined=*/false, /*assert_mandatory=*/false);
  } catch (const dealii::ExceptionBase& e) {
    throw InputError{describe(e, file)};
  }
}

// The typed parameters of `prm`; bad values become InputError naming the file.
coupling::SceneParameters parse_parameters(ParameterHandler& prm, const std::string& file) {
  coupling::SceneParameters parameters;
  try {
    parameters.parse(prm);
  } catch (const std::invalid_argument& e) {
    throw InputError{file + ": " + e.what()};
  } catch (const dealii::ExceptionBase& e) {
    // A value the pattern accepts but the conversion cannot hold (e.g. a subnormal 1e-320).
    throw InputError{describe(e, file)};
  }
  return parameters;
}

// Runs `body` and turns its errors into one line on `err` and the exit code: 2 for input
// errors (the scene, named by `subject`), 1 for run failures.
template <class Body>
int with_exit_codes(const std::string& subject, std::ostream& err, Body&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    err << "demfe: error: " << e.message << '\n';
    return 2;
  } catch (const SceneError& e) {
    err << "demfe: error: " << subject << ": " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    err << "demfe: run failed: " << e.what() << '\n';
    return 1;
  }
}

// Entries that may change when a run continues from its checkpoint: the knobs of the time
// integration and of the guards, the thread count (it changes only the order of the sums, so the
// run differs from an unchanged one by round-off), and what is written how often. Everything else
// shapes the state the checkpoint holds (specimen, contact law, load program...) and is refused.
const std::vector<std::string> kResumableEntries = {
    "Scene/threads",
    "Numerics/local damping",         "Numerics/viscous damping",
    "Numerics/time step safety",      "Numerics/time step update interval",
    "Numerics/density scaling step",  "Numerics/guard interval",
    "Numerics/guard step travel",     "Numerics/guard overlap",
    "Numerics/spatial sort interval", "Oedometer/stress overshoot limit",
    "Output/history interval",        "Output/particle interval",
    "Output/progress interval",       "Output/history flush interval",
    "Output/checkpoint interval",     "Output/checkpoint minutes",
    "Output/plots"};

// Continues the run in `run_dir` from its checkpoint, with the resolved parameters of its
// first run (scene.prm, whose first line names the original scene file) and the allowed
// overrides.
int resume(const std::string& run_dir, const std::vector<std::string>& overrides, std::ostream& err) {
  return with_exit_codes(run_dir, err, [&] {
    const std::string file = (std::filesystem::path(run_dir) / "scene.prm").string();
    if (!std::filesystem::is_regular_file(file))
      throw InputError{run_dir + ": not a run directory (no scene.prm)"};
    std::string scene_file = file;
    {
      std::ifstream in(file);
      std::string first;
      std::getline(in, first);
      if (first.rfind(kSceneFileComment, 0) == 0) scene_file = first.substr(std::string(kSceneFileComment).size());
    }
    ParameterHandler prm;
    coupling::SceneParameters::declare(prm);
    read_scene_file(prm, file);
    for (const auto& o : overrides) {
      const std::string entry = collapse_whitespace(o.substr(0, o.find('=')));
      if (std::find(kResumableEntries.begin(), kResumableEntries.end(), entry) == kResumableEntries.end()) {
        std::string allowed;
        for (const auto& a : kResumableEntries) allowed += (allowed.empty() ? "" : ", ") + a;
        throw InputError{"--set '" + o + "' on resume: only these entries can change when a run continues: " +
                         allowed};
      }
      apply_override(prm, o);
    }
    coupling::Scene scene(parse_parameters(prm, file), std::filesystem::path(scene_file).parent_path().string());
    coupling::RunOptions options;
    options.scene_file = scene_file;
    options.output_directory = run_dir;
    options.resume = true;
    options.resume_overrides = overrides;
    if (!overrides.empty()) options.resolved_parameters = resolved_parameters(prm, scene_file);
    return scene.run(options) == coupling::RunStatus::completed ? 0 : 130;
  });
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    out << kUsage;
    return 0;
  }
  if (!args.empty() && args[0] == "--print-parameters") {
    if (args.size() > 1) {
      err << "demfe: error: --print-parameters takes no argument\n" << kUsage;
      return 2;
    }
    ParameterHandler prm;
    coupling::SceneParameters::declare(prm);
    prm.print_parameters(out, ParameterHandler::Text);
    return 0;
  }
  if (!args.empty() && args[0] == "destructuring") {
    if (args.size() != 3) {
      err << "demfe: error: destructuring needs two run directories (cemented, uncemented)\n" << kUsage;
      return 2;
    }
    try {
      out << coupling::write_destructuring(args[1], args[2]) << '\n';
      return 0;
    } catch (const std::exception& e) {
      err << "demfe: error: destructuring: " << e.what() << '\n';
      return 2;
    }
  }
  if (!args.empty() && args[0] == "resume") {
    std::vector<std::string> overrides;
    std::string problem = args.size() < 2 || args[1].rfind("--", 0) == 0 ? "resume needs one run directory" : "";
    for (std::size_t k = 2; k < args.size() && problem.empty(); k += 2) {
      if (args[k] != "--set" || k + 1 >= args.size())
        problem = "resume takes a run directory and --set \"Section/name=value\" pairs, not '" + args[k] + "'";
      else
        overrides.push_back(args[k + 1]);
    }
    if (!problem.empty()) {
      err << "demfe: error: " << problem << "\n" << kUsage;
      return 2;
    }
    return resume(args[1], overrides, err);
  }
  Command cmd;
  try {
    cmd = parse_args(args);
  } catch (const InputError& e) {
    err << "demfe: error: " << e.message << "\n" << kUsage;
    return 2;
  }

  return with_exit_codes(cmd.scene, err, [&] {
    if (!std::filesystem::is_regular_file(cmd.scene))
      throw InputError{cmd.scene + ": no such scene file"};
    ParameterHandler prm;
    coupling::SceneParameters::declare(prm);
    read_scene_file(prm, cmd.scene);
    // The preset's entries replace the scene's; --set entries replace both.
    if (!cmd.preset.empty()) read_scene_file(prm, preset_file(cmd.preset));
    for (const auto& o : cmd.overrides) apply_override(prm, o);
    const coupling::SceneParameters parameters = parse_parameters(prm, cmd.scene);
    const std::filesystem::path scene_path(cmd.scene);
    coupling::Scene scene(parameters, scene_path.parent_path().string());

    if (cmd.verb == "check") {
      if (!cmd.preset.empty()) out << "preset " << preset_file(cmd.preset) << '\n';
      for (const auto& l : scene.effects_table()) out << l << '\n';
      for (const auto& l : scene.numerical_checks()) out << l << '\n';
      out << cmd.scene << ": ok\n";
      return 0;
    }
    coupling::RunOptions options;
    options.scene_file = cmd.scene;
    if (!cmd.preset.empty()) options.preset_file = preset_file(cmd.preset);
    const std::string name = parameters.scene.name.empty() ? scene_path.stem().string() : parameters.scene.name;
    options.output_directory = cmd.output.empty() ? (std::filesystem::path("runs") / name).string() : cmd.output;
    options.resolved_parameters = resolved_parameters(prm, cmd.scene);
    return scene.run(options) == coupling::RunStatus::completed ? 0 : 130;
  });
}

}  // namespace demfe::apps
