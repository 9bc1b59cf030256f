#include "coupling/run_analysis.h"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "coupling/run_output.h"
#include "dem/analysis.h"

namespace demfe::coupling {

StageLine read_loading_stages(const std::string& run_dir) {
  const std::string path = run_dir + "/stages.csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read (is '" + run_dir + "' an oedometer run directory?)");
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  {
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  }
  auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return k;
    throw std::runtime_error(path + ": no column '" + name + "'");
  };
  const std::size_t c_target = column("sigma_target_Pa"), c_sigma = column("sigma_v_Pa"), c_e = column("e");
  StageLine line;
  double last_target = -1.0;
  int row = 1;
  for (std::string text; std::getline(in, text); ++row) {
    if (text.empty()) continue;
    std::vector<double> v;
    std::stringstream rs(text);
    for (std::string cell; std::getline(rs, cell, ',');) {
      try {
        v.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw std::runtime_error(path + ": row " + std::to_string(row) + ": '" + cell + "' is not a number");
      }
    }
    if (v.size() != names.size())
      throw std::runtime_error(path + ": row " + std::to_string(row) + " has " + std::to_string(v.size()) +
                               " values for " + std::to_string(names.size()) + " columns");
    if (v[c_target] <= last_target) continue;  // unloading or creep stages
    last_target = v[c_target];
    line.sigma.push_back(v[c_sigma]);
    line.e.push_back(v[c_e]);
  }
  if (line.sigma.empty()) throw std::runtime_error(path + ": no loading stages");
  return line;
}

std::string write_destructuring(const std::string& cemented_dir, const std::string& uncemented_dir) {
  const StageLine c = read_loading_stages(cemented_dir), u = read_loading_stages(uncemented_dir);
  const dem::CompressionAnalysis ca = dem::analyse_compression(c.sigma, c.e);
  const dem::DestructuringFit f = dem::fit_destructuring(c.sigma, c.e, u.sigma, u.e, ca.yield_stress);
  std::ostringstream js;
  js << std::setprecision(10) << "{\n  \"cemented_run\": " << json_string(cemented_dir)
     << ",\n  \"uncemented_run\": " << json_string(uncemented_dir) << ",\n  \"yield_stress_Pa\": " << f.yield_stress
     << ",\n  \"additional_voids_at_yield\": " << f.additional_voids_at_yield << ",\n  \"beta\": " << f.beta
     << ",\n  \"structure_index\": " << f.structure_index << ",\n  \"fit\": {\"slope\": " << f.fit.slope
     << ", \"intercept\": " << f.fit.intercept << ", \"r2\": " << f.fit.r2 << ", \"points\": " << f.fit.points
     << "}\n}\n";
  write_file_atomically(cemented_dir + "/destructuring.json", js.str());
  std::ostringstream s;
  s << std::setprecision(4) << "destructuring (Liu & Carter): yield stress " << f.yield_stress
    << " Pa, delta_e at yield " << f.additional_voids_at_yield << ", beta " << f.beta << ", structure index S "
    << f.structure_index << " (r2 " << f.fit.r2 << ", " << f.fit.points << " points); written to " << cemented_dir
    << "/destructuring.json";
  return s.str();
}

}  // namespace demfe::coupling
