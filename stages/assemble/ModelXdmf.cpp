#include "hexflesh/assemble/ModelXdmf.h"

#include <fmt/core.h>

#include <cmath>
#include <fstream>

#include "hexflesh/util/Error.h"
#include "hexflesh/util/PlainDecimal.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// An HDF5 dataset as an XDMF data item: its shape and the element type (NumberType, Precision).
struct Dataset {
  std::string path;
  std::string shape;
  const char* type;
  int precision;
};

std::string dataItem(const std::string& h5, const Dataset& d, const char* indent) {
  return fmt::format(
      "{}<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}</DataItem>\n", indent,
      d.shape, d.type, d.precision, h5, d.path);
}

std::string attribute(const std::string& h5, const std::string& name, const char* type, const char* centre,
                      const Dataset& d) {
  return fmt::format("      <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n{}      </Attribute>\n",
                     escaped(name), type, centre, dataItem(h5, d, "        "));
}

/// Column `column` of a rows × columns table, as an XDMF hyperslab data item.
std::string columnItem(const std::string& h5, const Dataset& table, std::uint64_t rows, std::uint64_t column,
                       const char* indent) {
  return fmt::format(
      "{0}<DataItem ItemType=\"HyperSlab\" Dimensions=\"{1} 1\" Type=\"HyperSlab\">\n"
      "{0}  <DataItem Dimensions=\"3 2\" Format=\"XML\">0 {2} 1 1 {1} 1</DataItem>\n"
      "{3}"
      "{0}</DataItem>\n",
      indent, rows, column, dataItem(h5, table, (std::string(indent) + "  ").c_str()));
}

/// Column `column` of a rows × columns table, as a scalar cell attribute.
std::string columnAttribute(const std::string& h5, const std::string& name, const Dataset& table, std::uint64_t rows,
                            std::uint64_t column) {
  return fmt::format("      <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n{}      </Attribute>\n",
                     escaped(name), columnItem(h5, table, rows, column, "        "));
}

/// The node positions, which model.h5 does not store: per axis a, origin_a + ijk_a · voxelSize_a,
/// an XDMF function of the columns of /nodes/ijk. The indices are declared Float 8 (HDF5 converts the
/// stored int32 as it reads): ParaView's XDMF Reader evaluates a function in its operand's type, and
/// in integers 0.5 · ijk would be truncated.
std::string nodePositions(const std::string& h5, const GridFrame& frame, std::uint64_t n) {
  const Dataset ijk{"/nodes/ijk", fmt::format("{} 3", n), "Float", 8};
  std::string items;
  for (int axis = 0; axis < 3; ++axis) {
    const double origin = frame.origin[axis];
    items += fmt::format(
        "        <DataItem ItemType=\"Function\" Function=\"$0 * {} {} {}\" Dimensions=\"{}\">\n{}        "
        "</DataItem>\n",
        plainDecimal(frame.voxelSize[axis]), origin < 0 ? '-' : '+', plainDecimal(std::abs(origin)), n,
        columnItem(h5, ijk, n, std::uint64_t(axis), "          "));
  }
  return "      <Geometry GeometryType=\"X_Y_Z\">\n" + items + "      </Geometry>\n";
}

}  // namespace

void writeModelXdmf(const std::filesystem::path& path, const std::string& h5Name, const AssembledModel& model) {
  const solver::SolverModel& s = model.solver;
  writeModelXdmf(path, h5Name,
                 XdmfModel{s.frame, s.elementCount(), s.nodeCount(), s.muscles.size(), model.materialNames,
                           model.layerNames, model.layerMaterial});
}

void writeModelXdmf(const std::filesystem::path& path, const std::string& h5Name, const XdmfModel& model) {
  const std::uint64_t e = model.elements, n = model.nodes, m = model.materialNames.size(), u = model.muscles;
  const std::string h5 = escaped(h5Name);
  const auto rows = [](std::uint64_t r) { return fmt::format("{}", r); };
  const auto table = [](std::uint64_t r, std::uint64_t c) { return fmt::format("{} {}", r, c); };

  std::string xml =
      "<?xml version=\"1.0\" ?>\n<!-- hexflesh model (docs/assemble.md): open in ParaView; the data is in " + h5 +
      " -->\n<Xdmf Version=\"3.0\">\n  <Domain>\n    <Grid Name=\"hexflesh model\" GridType=\"Uniform\">\n";
  xml += fmt::format("      <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"{}\">\n", e);
  xml += dataItem(h5, {"/elements/nodes", table(e, 8), "Int", 4}, "        ");
  xml += "      </Topology>\n";
  xml += nodePositions(h5, model.frame, n);

  xml += attribute(h5, "mu", "Scalar", "Cell", {"/elements/mu", rows(e), "Float", 8});
  xml += attribute(h5, "kappa", "Scalar", "Cell", {"/elements/kappa", rows(e), "Float", 8});
  xml += attribute(h5, "density", "Scalar", "Cell", {"/elements/density", rows(e), "Float", 8});
  xml +=
      attribute(h5, "dominant_material", "Scalar", "Cell", {"/display/elements/dominant_material", rows(e), "Int", 4});
  xml += attribute(h5, "epidermis_type", "Scalar", "Cell", {"/display/elements/epidermis_type", rows(e), "UChar", 1});
  const Dataset materialWeights{"/display/elements/material_weights", table(e, m), "Float", 4};
  for (std::uint64_t c = 0; c < m; ++c)
    xml += columnAttribute(h5, "material_weight:" + model.materialNames[c], materialWeights, e, c);
  for (std::size_t l = 0; l < model.layerNames.size(); ++l)
    xml += columnAttribute(h5, "layer_weight:" + model.layerNames[l], materialWeights, e,
                           std::uint64_t(model.layerMaterial[l]));
  if (u > 0) {
    xml += attribute(h5, "dominant_muscle", "Scalar", "Cell", {"/display/elements/dominant_muscle", rows(e), "Int", 4});
    xml += attribute(h5, "muscle_weight", "Scalar", "Cell", {"/display/elements/muscle_weight", rows(e), "Float", 4});
    xml += attribute(h5, "fibre_direction", "Vector", "Cell",
                     {"/display/elements/fibre_direction", table(e, 3), "Float", 4});
  }

  xml += attribute(h5, "node_kind", "Scalar", "Node", {"/nodes/kind", rows(n), "UChar", 1});
  xml += attribute(h5, "rigid_group", "Scalar", "Node", {"/nodes/rigidGroup", rows(n), "Int", 4});
  xml += attribute(h5, "sliding_surface", "Scalar", "Node", {"/nodes/slidingSurface", rows(n), "Int", 4});
  xml += attribute(h5, "sliding_distance", "Scalar", "Node", {"/nodes/slidingDistance", rows(n), "Float", 8});
  xml += attribute(h5, "restriction", "Scalar", "Node", {"/display/nodes/restriction", rows(n), "Int", 4});
  xml += "    </Grid>\n  </Domain>\n</Xdmf>\n";

  writeTextFile(path, xml);
}

}  // namespace hexflesh
