#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh {

/// Incremental 128-bit content hash (XXH3-128). Stage caches and provenance hash data, never file
/// bytes of containers that carry times or UUIDs (CONTRIBUTING.md, "The determinism rule").
class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  Hasher& bytes(const void* data, std::size_t size);
  /// Strings are length-prefixed, so ("ab","c") and ("a","bc") hash differently.
  Hasher& text(const std::string& value);
  Hasher& number(double value);
  Hasher& number(std::int64_t value);
  /// The hash of everything added so far, as 32 lowercase hex digits.
  std::string hex() const;

 private:
  void* state_;
};

/// Hash of a file's bytes, 32 hex digits. Throws Error naming the file if it cannot be read.
std::string hashFile(const std::filesystem::path& path);
/// hashFile for the inputs a cache key names (meshes, NURBS files): remembered for the process while the
/// file's size and modification time stay the same, since the keys of N chunks each hash the same
/// inputs. Outputs, whose checks must see a change made within a clock tick, take hashFile.
std::string hashInputFile(const std::filesystem::path& path);

}  // namespace hexflesh
