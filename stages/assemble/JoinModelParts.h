#pragma once
// model.h5 joined from the chunks' model parts (assemble --join N; docs/assemble.md, "Chunks").
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/assemble/AssembleModel.h"
#include "hexflesh/assemble/ModelPart.h"
#include "hexflesh/assemble/ReadSlidingField.h"

namespace hexflesh {

/// What the join takes besides the parts: the model's grid frame and input hash, its sliding surfaces'
/// fields (from the chunks' level sets, slidingFieldOfBounds) and bound surfaces (binding.h5), and what
/// writeModelProvenance writes.
struct JoinedModelGlobals {
  GridFrame frame;
  std::string inputHash;
  std::vector<solver::SlidingSurfaceField> slidingSurfaces;
  std::vector<solver::BoundSurface> boundSurfaces;
  StageKeys keys;
  Provenance provenance;
  std::string parametersJson;
};

/// How large the joined model is, and how many HDF5 virtual mappings it took.
struct JoinedModelCounts {
  std::int64_t elements = 0, nodes = 0, fibres = 0, fibresWithoutDirection = 0, mappedDatasets = 0, mappings = 0;
};

/// Writes `path`, model.h5 in the folder that holds the parts at `parts` (paths relative to it, e.g.
/// "chunk-0-of-4/model.part.h5"): every row dataset (per element, node, fibre, muscle pair, anchor) an
/// HDF5 virtual dataset that maps each part's runs (PartRun) to their rows, nothing copied; every other
/// dataset of the parts (names, materials, muscles) copied from the first part that has it; the root
/// attributes and the sliding and bound surfaces from `globals`. The same data as one assemble of the
/// whole grid writes (the tests compare them). Throws Error naming the part whose runs overlap, leave a
/// row of the model uncovered, or disagree with the others on the model's size.
JoinedModelCounts writeJoinedModel(const std::filesystem::path& path, const std::filesystem::path& folder,
                                   const std::vector<std::string>& parts, const JoinedModelGlobals& globals);

/// Per sliding surface, the union of the parts' bounds of its nodes (`parts`: the parts' indices, named
/// by `partNames` in messages). Throws Error if no part's nodes slide on a surface.
std::vector<PointBounds> joinedSlidingBounds(const std::vector<ModelPartIndex>& parts,
                                             const std::vector<std::string>& partNames,
                                             const std::vector<std::string>& surfaceNames);

/// The joined model read back through its mapping (solver::readModel, which validates it) with the
/// display data its exports need (model.inp, model.xdmf): materials, layers, restrictions, each
/// element's dominant material.
AssembledModel readJoinedModel(const std::filesystem::path& path);

}  // namespace hexflesh
