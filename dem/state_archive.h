// Binary archive of a run's state for checkpoints (issue "Robustness"; docs/output.md
// "Checkpoints"). Values are stored as their bytes, so a state read back is bit-identical to the
// state written: a resumed run continues exactly as the uninterrupted one would (same build,
// same machine type). Sections carry a tag that is checked on reading, so a file from another
// layout stops with a message naming the section instead of being misread.
//
// File layout (StateFile): magic "DEMFE-STATE", format version, payload length, FNV-1a 64-bit
// checksum of the payload, payload. A truncated or corrupt file is refused.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "dem/types.h"

namespace demfe::dem {

// A checkpoint that cannot be read (missing, truncated, corrupt, other layout).
class StateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Plain data: numbers, enums and structs of numbers and fixed-size Eigen vectors (no pointers,
// no containers), copied as bytes. Eigen's fixed-size vectors are plain arrays of doubles but
// declare their own copy constructor, hence a check weaker than trivially-copyable: standard
// layout and a trivial destructor (which every owner of memory, std::string included, lacks).
template <class T>
constexpr bool is_plain_data_v =
    std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;
static_assert(is_plain_data_v<Vec3> && !is_plain_data_v<std::string> && !is_plain_data_v<std::vector<double>>);

class StateWriter {
 public:
  // Tag of the next section (checked by StateReader::section).
  void section(const std::string& tag) { put(tag); }

  template <class T>
  void put(const T& value) {
    static_assert(is_plain_data_v<T>, "put: value must be plain data");
    buffer_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    buffer_.append(s);
  }
  void put(bool b) { put<std::uint8_t>(b ? 1 : 0); }
  template <class T>
  void put(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    if constexpr (is_plain_data_v<T> && !std::is_same_v<T, bool>)
      buffer_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    else
      for (const auto& v : values) put(v);
  }
  // The full state of a Mersenne-Twister engine (its standard text form).
  void put_rng(const std::mt19937_64& rng);
  // A hash map's entries as (key, value) pairs in key order: the file does not depend on the
  // map's bucket layout.
  template <class Map>
  void put_map(const Map& map) {
    std::vector<std::pair<typename Map::key_type, typename Map::mapped_type>> entries(map.begin(), map.end());
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    put(entries);
  }

  const std::string& bytes() const { return buffer_; }

 private:
  std::string buffer_;
};

class StateReader {
 public:
  explicit StateReader(std::string bytes) : buffer_(std::move(bytes)) {}

  // Reads a section tag; throws StateError when it is not `tag`.
  void section(const std::string& tag);

  template <class T>
  T get() {
    T value;
    get(value);
    return value;
  }
  template <class T>
  void get(T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      take(&b, 1);
      value = b != 0;
    } else if constexpr (std::is_same_v<T, std::string>) {
      value.resize(get_size(1));
      take(value.data(), value.size());
    } else {
      static_assert(is_plain_data_v<T>, "get: value must be plain data");
      take(&value, sizeof(T));
    }
  }
  template <class T>
  void get(std::vector<T>& values) {
    if constexpr (is_plain_data_v<T> && !std::is_same_v<T, bool>) {
      values.resize(get_size(sizeof(T)));
      take(values.data(), values.size() * sizeof(T));
    } else {
      values.resize(get_size(1));
      for (std::size_t k = 0; k < values.size(); ++k) {
        T v;
        get(v);
        values[k] = v;
      }
    }
  }
  void get_rng(std::mt19937_64& rng);
  // Entries written by StateWriter::put_map (replaces the map's contents).
  template <class Map>
  void get_map(Map& map) {
    std::vector<std::pair<typename Map::key_type, typename Map::mapped_type>> entries;
    get(entries);
    map.clear();
    map.insert(entries.begin(), entries.end());
  }

  bool at_end() const { return offset_ == buffer_.size(); }

 private:
  // A count of items of at least `min_item_bytes` each, checked against the bytes left.
  std::size_t get_size(std::size_t min_item_bytes);
  void take(void* out, std::size_t n);
  std::string buffer_;
  std::size_t offset_ = 0;
};

// Reading and writing whole state files.
namespace state_file {
// Raised whenever the saved layout of any part changes (v2: MembraneEnergy gained its bending
// term; v3: the scene keeps the cell of its specimen envelope; v4: bond sets keep their
// compression stiffness factor; v5: the FE membrane keeps whether its axial motion is
// prescribed; v6: and its pressure corrections; v7: per triangle corner; v8: the particles' list
// margins; v9: the critical step's per-particle contact stiffness sums instead of per contact;
// v10: pair global ids and overlap releases beside the pair list; the triaxial shear's sigma3
// check; v11: the triaxial shear's speed, fixed at the end of consolidation).
constexpr std::uint32_t format_version = 11;
// FNV-1a 64-bit hash of `bytes`.
std::uint64_t checksum(const std::string& bytes);
// Writes header + payload to `path` through `path`.tmp and a rename (a reader never sees a
// partial file). Throws StateError naming the file when it cannot be written (e.g. disk full).
void write(const std::string& path, const StateWriter& state);
// Reads and checks a file written by write(); throws StateError naming the file and the defect.
StateReader read(const std::string& path);
}  // namespace state_file

}  // namespace demfe::dem
