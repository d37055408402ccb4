#include "hexflesh/hdf5/Provenance.h"

namespace hexflesh {

void writeProvenance(TableFile& file, const Provenance& provenance) {
  file.setAttribute("/", "stage", provenance.stage);
  file.setAttribute("/", "program_version", provenance.programVersion);
  file.setAttribute("/", "input_hash", provenance.inputHash);
  file.setAttribute("/", "chunk", provenance.chunk);
}

Provenance readProvenance(const TableFile& file) {
  return {file.stringAttribute("/", "stage"), file.stringAttribute("/", "program_version"),
          file.stringAttribute("/", "input_hash"), file.stringAttribute("/", "chunk")};
}

}  // namespace hexflesh
