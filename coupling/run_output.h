// The run directory and everything written into it (DESIGN §7 "Output"):
//   scene.prm      the resolved parameters (file + --set overrides, every entry)
//   log.txt        what the run printed, line by line
//   history.csv    one row per history interval; header snake_case with unit suffix
//   particles.pvd  index of particles_NNNNNN.vtu, opened directly by ParaView
//   summary.json   scene, active effects, steps, wall time, time per phase, final values, status
// Every file except the log is written under a temporary name and renamed into place, so a killed
// run leaves complete files only (history.csv is rewritten whole at each flush).
#pragma once

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "dem/state_archive.h"

namespace demfe::coupling {

// Writes `content` to `path` atomically (temporary file in the same directory, then rename).
// Throws std::runtime_error naming the file on failure.
void write_file_atomically(const std::string& path, const std::string& content);

// Text of a JSON string literal for `s` (quotes and escapes included).
std::string json_string(const std::string& s);

class RunLog {
 public:
  // append: a resumed run continues the log of the interrupted one.
  explicit RunLog(const std::string& path, bool append = false);
  // Prints to stdout and appends to the log file, flushing each line.
  void line(const std::string& text);

 private:
  std::ofstream file_;
};

class HistoryWriter {
 public:
  HistoryWriter(std::string path, std::vector<std::string> columns);
  // Appends one row (same order and count as the columns).
  void add_row(const std::vector<double>& values);
  // Rewrites the whole file atomically.
  void flush() const;
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return rows_.size(); }
  const std::vector<double>& last_row() const { return last_; }
  // Checkpoint of the rows so far (a resumed run rewrites the file from them, so rows written
  // after the checkpoint by the interrupted run are replaced, never duplicated).
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);  // throws dem::StateError when the columns differ

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::vector<std::string> rows_;
  std::vector<double> last_;
};

// A VTU series with its .pvd index, rewritten after every new file.
class VtuSeries {
 public:
  VtuSeries(std::string directory, std::string base_name);
  // Returns the path the next file must be written to (directory/base_NNNNNN.vtu).
  std::string next_path() const;
  // Records the file written at next_path() for simulated time t and rewrites the index.
  void commit(double time);
  std::size_t size() const { return entries_.size(); }
  // Checkpoint of the files written so far; a resumed series continues with the next index.
  void save(dem::StateWriter& out) const;
  void load(dem::StateReader& in);

 private:
  std::string directory_, base_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace demfe::coupling
