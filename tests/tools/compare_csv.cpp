// compare_csv ACTUAL EXPECTED "col=rel,abs;col=rel,abs;..."
// Compares the named columns of two CSV files row by row: |a - e| <= abs + rel |e|, or both nan.
// Both files must have the same number of rows and contain the named columns. Prints each
// mismatch (file, row, column, both values) and exits 1 on any, 2 on unreadable input.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
  return out;
}

bool read(const std::string& path, Table& t) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "compare_csv: cannot open " << path << '\n';
    return false;
  }
  std::string line;
  if (!std::getline(in, line)) return false;
  t.header = split(line, ',');
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    for (const auto& v : split(line, ',')) row.push_back(std::stod(v));
    if (row.size() != t.header.size()) {
      std::cerr << "compare_csv: " << path << ": row with " << row.size() << " values for "
                << t.header.size() << " columns\n";
      return false;
    }
    t.rows.push_back(row);
  }
  return true;
}

int column(const Table& t, const std::string& name) {
  for (std::size_t k = 0; k < t.header.size(); ++k)
    if (t.header[k] == name) return static_cast<int>(k);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: compare_csv ACTUAL EXPECTED \"col=rel,abs;...\"\n";
    return 2;
  }
  Table a, e;
  if (!read(argv[1], a) || !read(argv[2], e)) return 2;
  if (a.rows.size() != e.rows.size()) {
    std::cerr << "compare_csv: " << a.rows.size() << " rows in " << argv[1] << ", expected "
              << e.rows.size() << '\n';
    return 1;
  }
  int failures = 0;
  for (const auto& spec : split(argv[3], ';')) {
    const auto eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    const auto tol = split(spec.substr(eq + 1), ',');
    const double rel = std::stod(tol.at(0)), abs = std::stod(tol.at(1));
    const int ca = column(a, name), ce = column(e, name);
    if (ca < 0 || ce < 0) {
      std::cerr << "compare_csv: column '" << name << "' missing\n";
      return 2;
    }
    for (std::size_t r = 0; r < a.rows.size(); ++r) {
      const double va = a.rows[r][ca], ve = e.rows[r][ce];
      // Two nan values agree (a quantity undefined in both runs, e.g. before the creep stages).
      if (std::isnan(va) && std::isnan(ve)) continue;
      if (!(std::abs(va - ve) <= abs + rel * std::abs(ve))) {
        if (++failures <= 20)
          std::cerr << "row " << r + 1 << ", " << name << ": " << va << " vs expected " << ve << '\n';
      }
    }
  }
  if (failures) std::cerr << "compare_csv: " << failures << " values outside tolerance\n";
  return failures ? 1 : 0;
}
