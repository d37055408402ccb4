#pragma once
#include <filesystem>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/tables/ReadTable.h"
#include "hexflesh/voxel/VoxelModel.h"
namespace hexflesh {

/// fibres.h5's format; hexflesh-fibres writes it.
inline constexpr TableFormat kFibresFormat{"hexflesh-fibres", 1, "fibres", "fibres.h5"};

/// A muscle's row of fibres.h5's `/muscles`: its name, its volume and its largest active stress.
struct FibreMuscle {
  std::string name;
  int volume = 0;              ///< index of the muscle's volume
  double maxActiveStress = 0;  ///< MPa
};

/// How the direction of a muscle in an element was found.
enum class FibreSource : std::uint8_t {
  Converged = 0,  ///< mean of the directions at the samples whose inversion converged (equation 3)
  Boundary = 1,   ///< no sample converged; mean of the directions at the nearest points of the
                  ///< NURBS volume to samples outside it (the muscle mesh reaches beyond its tube)
  None = 2,       ///< no sample gave a direction: the direction is zero
};

/// The elements one muscle owns part of, with its weight and fibre direction in each.
struct MuscleFibres {
  std::vector<std::int32_t> element;       ///< #K element ids (rows of VoxelModel::elements), ascending
  std::vector<double> weight;              ///< #K equation 2 for the muscle's volume
  std::vector<Eigen::Vector3d> direction;  ///< #K unit fibre directions (zero for FibreSource::None)
  std::vector<FibreSource> source;         ///< #K
  std::vector<std::int32_t> samples;       ///< #K samples of the element inside the muscle
  std::vector<std::int32_t> converged;     ///< #K of which the inversion converged
};

/// Writes fibres.h5 (docs/formats.md): per muscle, the elements it owns part of with their weight,
/// fibre direction, its source and sample counts, and the element grid indices for merging chunks.
void writeMuscleFibres(const std::filesystem::path& path, const VoxelModel& model,
                       const std::vector<FibreMuscle>& muscles, const std::vector<MuscleFibres>& fibres,
                       const Provenance& provenance);

/// fibres.h5 as read back: per muscle, its row of `/muscles`, its elements and their grid indices.
struct FibresTable {
  struct Muscle {
    FibreMuscle muscle;
    MuscleFibres fibres;                                    ///< K rows, element ids ascending
    std::vector<std::array<std::int32_t, 3>> elementIndex;  ///< K, the elements' voxel grid indices
  };
  std::vector<Muscle> muscles;
};

/// Reads a fibres.h5 (of the whole grid or of one chunk) and checks its format, every dataset's
/// shape, that element ids ascend and that every source is a FibreSource. Errors name the file and
/// the dataset.
FibresTable readFibresTable(const TableFile& file);

/// What a later stage reads of the fibres stage: `folder`/fibres.h5, made from the inputs whose
/// fibres key is `fibresKey`, whose element ids lie within `elements` and have its grid indices.
FibresTable readCurrentFibres(const std::filesystem::path& folder, const std::string& fibresKey,
                              const VoxelModel& elements);

}  // namespace hexflesh
