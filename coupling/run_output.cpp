#include "coupling/run_output.h"

#include <deal.II/base/data_out_base.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace demfe::coupling {

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open '" + tmp + "' for writing");
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + tmp + "' (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

RunLog::RunLog(const std::string& path, bool append) : file_(path, append ? std::ios::app : std::ios::trunc) {
  if (!file_) throw std::runtime_error("cannot open log file '" + path + "'");
}

void RunLog::line(const std::string& text) {
  std::cout << text << '\n' << std::flush;
  file_ << text << '\n' << std::flush;
}

HistoryWriter::HistoryWriter(std::string path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {}

void HistoryWriter::add_row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::logic_error("history row has " + std::to_string(values.size()) + " values for " +
                           std::to_string(columns_.size()) + " columns");
  std::ostringstream row;
  row << std::setprecision(10);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k) row << ',';
    if (std::isfinite(values[k]))
      row << values[k];
    else
      row << "nan";
  }
  rows_.push_back(row.str());
  last_ = values;
}

void HistoryWriter::flush() const {
  std::string text;
  for (std::size_t k = 0; k < columns_.size(); ++k) text += (k ? "," : "") + columns_[k];
  text += '\n';
  for (const auto& r : rows_) text += r + '\n';
  write_file_atomically(path_, text);
}

VtuSeries::VtuSeries(std::string directory, std::string base_name)
    : directory_(std::move(directory)), base_(std::move(base_name)) {}

std::string VtuSeries::next_path() const {
  std::ostringstream name;
  name << base_ << '_' << std::setw(6) << std::setfill('0') << entries_.size() << ".vtu";
  return (std::filesystem::path(directory_) / name.str()).string();
}

void VtuSeries::commit(double time) {
  entries_.emplace_back(time, std::filesystem::path(next_path()).filename().string());
  std::ostringstream pvd;
  dealii::DataOutBase::write_pvd_record(pvd, entries_);
  write_file_atomically((std::filesystem::path(directory_) / (base_ + ".pvd")).string(), pvd.str());
}

void HistoryWriter::save(dem::StateWriter& out) const {
  out.section("history " + std::filesystem::path(path_).filename().string());
  out.put(columns_);
  out.put(rows_);
  out.put(last_);
}

void HistoryWriter::load(dem::StateReader& in) {
  in.section("history " + std::filesystem::path(path_).filename().string());
  std::vector<std::string> columns;
  in.get(columns);
  if (columns != columns_)
    throw dem::StateError("checkpoint has other columns for " + path_ + " than the scene (" +
                          std::to_string(columns.size()) + " against " + std::to_string(columns_.size()) + ")");
  in.get(rows_);
  in.get(last_);
}

void VtuSeries::save(dem::StateWriter& out) const {
  out.section("series " + base_);
  out.put<std::uint64_t>(entries_.size());
  for (const auto& [t, name] : entries_) {
    out.put(t);
    out.put(name);
  }
}

void VtuSeries::load(dem::StateReader& in) {
  in.section("series " + base_);
  entries_.resize(in.get<std::uint64_t>());
  for (auto& [t, name] : entries_) {
    in.get(t);
    in.get(name);
  }
}

}  // namespace demfe::coupling
