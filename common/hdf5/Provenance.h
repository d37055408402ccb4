#pragma once
#include <string>

#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

/// Where a table came from: the stage that wrote it, the program version, the hash of every input
/// and parameter it was made from (its stage-cache key), and the chunk, if any. Later stages compare
/// inputHash against what they expect, so a table made from other inputs is refused.
struct Provenance {
  std::string stage;
  std::string programVersion;
  std::string inputHash;
  std::string chunk;  ///< "" for a whole run, else "K/N"
};

/// Writes the provenance as attributes of the file's root group.
void writeProvenance(TableFile& file, const Provenance& provenance);
Provenance readProvenance(const TableFile& file);

}  // namespace hexflesh
