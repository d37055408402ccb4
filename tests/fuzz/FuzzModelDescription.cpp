// Fuzz target: model.yaml as loadModelDescription reads it, and the attachment regions of its harmonic
// muscles as the fibres stage parses them. Any input must give a ModelDescription or a hexflesh::Error;
// anything else (a crash, another exception, a sanitizer report) is a bug.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/util/Error.h"

namespace {

/// A folder with the files the seeds name, so that inputs get past the file checks into the rest.
const std::filesystem::path& folder() {
  static const std::filesystem::path path = [] {
    const auto made = std::filesystem::temp_directory_path() / ("hexflesh-fuzz-model-" + std::to_string(getpid()));
    std::filesystem::create_directories(made);
    for (const char* name : {"skin.ply", "muscle.ply", "skin_top.ply", "skull.ply", "muscle.nurbs", "bust.obj"})
      std::ofstream(made / name) << "";
    return made;
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = folder() / "model.yaml";
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    const hexflesh::ModelDescription model = hexflesh::loadModelDescription(file);
    (void)model.levelCount();
    for (const auto& volume : model.volumes)
      if (volume.muscle && volume.muscle->fibres == hexflesh::MuscleSpec::FibreField::Harmonic)
        for (const std::string* region : {&volume.muscle->origin, &volume.muscle->insertion}) try {
            (void)hexflesh::parseAttachmentRegion(*region, "fuzz");
          } catch (const hexflesh::Error&) {
          }
  } catch (const hexflesh::Error&) {
  }
  return 0;
}
