#pragma once
// What the report reads of a pipeline work folder (docs/report.md): the assembled model, its
// materials, layers, fibres and restricted nodes, the Table 2 summary and, if the model was
// simulated, the first and the last frame.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/solver/SolverArrays.h"
#include "hexflesh/solver/SolverModel.h"

namespace hexflesh::report {

/// A colouring of the elements by category (a material, a layer): names and, per element, the index
/// of its category.
struct ElementCategories {
  std::vector<std::string> names;       ///< C category names, in legend order
  std::vector<std::string> colourKeys;  ///< C names to pick each category's colour by (a material)
  std::vector<std::int32_t> ofElement;  ///< E category indices
};

/// The frames of a simulation: the pictures show the first and the last, the viewer all of them.
struct SimulationFrames {
  std::int64_t frames = 0, steps = 0;
  std::vector<double> times;         ///< F frame times, ms
  std::vector<float> displacement;   ///< F × N × 3, mm
  std::vector<float> vonMises;       ///< F × E, MPa
  double firstTime = 0, lastTime = 0;  ///< ms
  double timeStep = 0, criticalTimeStep = 0;               ///< ms
  std::string backend;
  std::optional<double> msPerStep;  ///< wall ms per step, from logs/simulate.log

  /// Frame `f`'s node displacements (N, mm) and element stresses (E, MPa).
  std::vector<solver::Vec4> displacementOf(std::int64_t f) const;
  std::vector<float> vonMisesOf(std::int64_t f) const;
};

struct ReportInputs {
  std::filesystem::path work;
  std::string name;                                  ///< the model (summary.json "model")
  solver::SolverModel model;                         ///< model.h5 as the solver reads it
  std::vector<std::array<double, 3>> nodePositions;  ///< N, mm
  ElementCategories materials;                       ///< by dominant material (model.h5 display/)
  std::optional<ElementCategories> layers;           ///< by dominant layer, if the model has layers
  std::vector<std::string> restrictionNames;         ///< the restricting surfaces (model.h5 display/)
  std::vector<std::int32_t> nodeRestriction;         ///< N: index into restrictionNames, or −1
  nlohmann::json summary;                            ///< summary.json (docs/assemble.md)
  std::string assembledOn;                           ///< model.h5's modification date, UTC, YYYY-MM-DD
  std::optional<SimulationFrames> simulation;        ///< sim/sim.h5, if there is one
};

/// Reads `work`: model.h5, summary.json, materials.h5 and elements.h5 (for the layers, if the model
/// has them), sim/sim.h5 and logs/simulate.log if present. Throws Error naming the file and
/// what is wrong: a missing folder or file (and the stage that writes it), a table made from other
/// inputs than model.h5 (its input hash), a simulation of another model.
ReportInputs readReportInputs(const std::filesystem::path& work);

/// The dominant layer of every element. Categories: the epidermis (if any), each layer (named
/// "layer (material)" where the two differ), the carrying
/// volume below its layers, and "other volumes" (elements mostly outside the carrying volume).
/// A layer's share of an element is the weight of the layer's material, capped by what is left of the
/// carrying volume's weight (a material several layers share counts for the first of them).
/// @param[in] materialWeights  E × M material weights (materials.h5)
/// @param[in] carrierWeight    E weights of the carrying volume (elements.h5 volume weights)
/// @param[in] layerNames, layerMaterials  L layers and their material columns
/// @param[in] epidermisMaterial  the epidermis's material column, or −1
ElementCategories dominantLayers(const std::vector<double>& materialWeights,
                                 const std::vector<std::string>& materialNames,
                                 const std::vector<double>& carrierWeight, const std::string& carrierName,
                                 const std::vector<std::string>& layerNames,
                                 const std::vector<std::int32_t>& layerMaterials, std::int32_t epidermisMaterial);

/// The wall milliseconds per step that hexflesh-simulate printed in `log` ("… (X ms/step, outputs
/// included) …"), if it did.
std::optional<double> msPerStepFromLog(const std::string& log);

}  // namespace hexflesh::report
