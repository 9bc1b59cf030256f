#include "dem/state_archive.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace demfe::dem {

namespace {
const char kMagic[] = "DEMFE-STATE";  // 11 characters, written without the terminating zero
}

void StateWriter::put_rng(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  put(s.str());
}

void StateReader::section(const std::string& tag) {
  std::string found;
  try {
    get(found);
  } catch (const StateError&) {
    throw StateError("checkpoint ends before section '" + tag + "'");
  }
  if (found != tag)
    throw StateError("checkpoint section '" + tag + "' expected, found '" +
                     (found.size() > 40 ? found.substr(0, 40) + "..." : found) +
                     "' (written by another version of demfe?)");
}

void StateReader::get_rng(std::mt19937_64& rng) {
  std::string text;
  get(text);
  std::istringstream s(text);
  s >> rng;
  if (!s) throw StateError("checkpoint holds a random-engine state that cannot be read");
}

std::size_t StateReader::get_size(std::size_t min_item_bytes) {
  std::uint64_t n = 0;
  take(&n, sizeof n);
  if (min_item_bytes > 0 && n > (buffer_.size() - offset_) / min_item_bytes)
    throw StateError("checkpoint holds a count of " + std::to_string(n) + " items that exceeds its size");
  return static_cast<std::size_t>(n);
}

void StateReader::take(void* out, std::size_t n) {
  if (n > buffer_.size() - offset_) throw StateError("checkpoint ends in the middle of a value");
  std::memcpy(out, buffer_.data() + offset_, n);
  offset_ += n;
}

namespace state_file {

std::uint64_t checksum(const std::string& bytes) {
  // FNV-1a (Fowler, Noll, Vo): h = (h xor byte) * 1099511628211, offset basis 14695981039346656037.
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void write(const std::string& path, const StateWriter& state) {
  const std::string tmp = path + ".tmp";
  const std::string& payload = state.bytes();
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw StateError("cannot open checkpoint file '" + tmp + "' for writing");
    const std::uint32_t version = format_version;
    const std::uint64_t size = payload.size(), sum = checksum(payload);
    out.write(kMagic, sizeof kMagic - 1);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw StateError("cannot write checkpoint file '" + tmp + "' (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw StateError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

StateReader read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StateError("cannot open checkpoint file '" + path + "'");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t header = sizeof kMagic - 1 + sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);
  if (all.size() < header || all.compare(0, sizeof kMagic - 1, kMagic) != 0)
    throw StateError("'" + path + "' is not a demfe checkpoint");
  std::uint32_t version = 0;
  std::uint64_t size = 0, sum = 0;
  std::size_t at = sizeof kMagic - 1;
  std::memcpy(&version, all.data() + at, sizeof version);
  at += sizeof version;
  std::memcpy(&size, all.data() + at, sizeof size);
  at += sizeof size;
  std::memcpy(&sum, all.data() + at, sizeof sum);
  at += sizeof sum;
  if (version != format_version)
    throw StateError("'" + path + "' has checkpoint format " + std::to_string(version) + ", this build reads " +
                     std::to_string(format_version));
  if (all.size() - at != size)
    throw StateError("'" + path + "' is truncated: " + std::to_string(all.size() - at) + " of " +
                     std::to_string(size) + " payload bytes");
  std::string payload = all.substr(at);
  if (checksum(payload) != sum) throw StateError("'" + path + "' is corrupt (checksum mismatch)");
  return StateReader(std::move(payload));
}

}  // namespace state_file

}  // namespace demfe::dem
