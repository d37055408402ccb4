#include "hexflesh/util/Hash.h"

#include <fmt/core.h>
#define XXH_INLINE_ALL
#include <xxhash.h>

#include <fstream>
#include <map>
#include <mutex>
#include <tuple>

#include "hexflesh/util/Error.h"

namespace hexflesh {

Hasher::Hasher() : state_(XXH3_createState()) { XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_)); }
Hasher::~Hasher() { XXH3_freeState(static_cast<XXH3_state_t*>(state_)); }

Hasher& Hasher::bytes(const void* data, std::size_t size) {
  XXH3_128bits_update(static_cast<XXH3_state_t*>(state_), data, size);
  return *this;
}
Hasher& Hasher::text(const std::string& value) {
  number(static_cast<std::int64_t>(value.size()));
  return bytes(value.data(), value.size());
}
Hasher& Hasher::number(double value) { return bytes(&value, sizeof value); }
Hasher& Hasher::number(std::int64_t value) { return bytes(&value, sizeof value); }

std::string Hasher::hex() const {
  const XXH128_hash_t h = XXH3_128bits_digest(static_cast<XXH3_state_t*>(state_));
  return fmt::format("{:016x}{:016x}", h.high64, h.low64);
}

std::string hashFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path.string()));
  Hasher hasher;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hasher.bytes(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(fmt::format("{}: read error", path.string()));
  return hasher.hex();
}

std::string hashInputFile(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::tuple<std::string, std::uintmax_t, std::filesystem::file_time_type::rep>, std::string> known;
  std::error_code sizeError, timeError;
  const std::uintmax_t size = std::filesystem::file_size(path, sizeError);
  const auto time = std::filesystem::last_write_time(path, timeError);
  if (sizeError || timeError) return hashFile(path);  // let the read name what is wrong
  const auto key = std::make_tuple(std::filesystem::absolute(path).lexically_normal().string(), size,
                                   time.time_since_epoch().count());
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto found = known.find(key);
    if (found != known.end()) return found->second;
  }
  std::string hash = hashFile(path);
  const std::lock_guard<std::mutex> lock(mutex);
  known.emplace(key, hash);
  return hash;
}

}  // namespace hexflesh
