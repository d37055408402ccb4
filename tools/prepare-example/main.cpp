// hexflesh-prepare-example: makes the shipped examples' input files from third-party meshes.
//
//   hexflesh-prepare-example forehead --source ../shared/data/real/bodyparts3d_head --output data/small/forehead
//   hexflesh-prepare-example armadillo --source ../shared/data/real/armadillo.obj --output data/small/armadillo
//
// Every output is written under a temporary name and renamed when all are complete; a second run with
// the same inputs and options writes the same bytes.
#include <CLI/CLI.hpp>

#include "Armadillo.h"
#include "Forehead.h"
#include "hexflesh/util/RunMain.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Make the example models' surfaces and model descriptions from third-party meshes: the BodyParts3D "
      "forehead (data/small/forehead) and the Stanford Armadillo (data/small/armadillo)."};
  app.require_subcommand(1);

  hexflesh::prepare::ForeheadOptions forehead;
  auto* f = app.add_subcommand("forehead", "the forehead of the paper's Figures 9-11 from the BodyParts3D head meshes");
  f->add_option("--source", forehead.source, "folder of the BodyParts3D head meshes (FMA<id>.stl)")
      ->required()
      ->check(CLI::ExistingDirectory);
  f->add_option("--output", forehead.output, "folder to write into")->required();
  f->add_option("--thickness", forehead.thickness, "soft-tissue thickness in front of the frontal bone, mm")
      ->capture_default_str();
  f->add_option("--voxel", forehead.voxel, "voxel edge of the distance grids the surfaces come from, mm")
      ->capture_default_str();
  f->add_option("--adaptivity", forehead.adaptivity, "OpenVDB mesh adaptivity in [0, 1] (larger: fewer triangles)")
      ->capture_default_str();
  f->add_option("--skin-fairing", forehead.skinFairing,
                "Taubin step pairs fairing the outer skin along the bone distance's gradient (0: none)")
      ->capture_default_str();
  f->add_option("--skin-fairing-offset", forehead.skinFairingOffset,
                "the fairing moves the skin at most this far from the offset surface, mm")
      ->capture_default_str();
  f->add_option("--midline", forehead.midline, "x of the sagittal midline, mm")->capture_default_str();
  f->add_option("--half-width", forehead.halfWidth, "crop: |x - midline| <= this, mm")->capture_default_str();
  f->add_option("--bottom", forehead.bottom, "crop: z >= this, mm")->capture_default_str();
  f->add_option("--top", forehead.top, "crop: z <= this, mm")->capture_default_str();
  f->add_option("--back", forehead.back, "crop: y <= this (the anterior part), mm")->capture_default_str();
  f->add_option("--galea-bottom", forehead.galeaBottom, "the galea covers the bone above this z, mm")
      ->capture_default_str();
  f->add_option("--galea-inner", forehead.galeaInner, "the galea starts this far in front of the bone, mm")
      ->capture_default_str();
  f->add_option("--galea-outer", forehead.galeaOuter, "the galea ends this far in front of the bone, mm")
      ->capture_default_str();
  f->add_option("--rigid-inset", forehead.rigidInset, "nodes farther outside the crop box shrunk by this are rigid, mm")
      ->capture_default_str();
  f->add_option("--model-voxel", forehead.modelVoxel, "grid.voxel_size of the model descriptions, mm")
      ->capture_default_str();
  f->add_option("--samples", forehead.samples, "grid.samples_per_axis of the model descriptions")
      ->capture_default_str();

  hexflesh::prepare::ArmadilloOptions armadillo;
  auto* a = app.add_subcommand("armadillo", "the multi-material Stanford Armadillo of the paper's Figure 13");
  a->add_option("--source", armadillo.source, "armadillo.obj")->required()->check(CLI::ExistingFile);
  a->add_option("--output", armadillo.output, "folder to write into")->required();
  a->add_option("--model-voxel", armadillo.modelVoxel, "grid.voxel_size of model.yaml, mm")->capture_default_str();
  a->add_option("--samples", armadillo.samples, "grid.samples_per_axis of model.yaml")->capture_default_str();
  a->add_option("--elements", armadillo.elements, "scale so that the volume is this many voxels")
      ->capture_default_str();
  a->add_option("--core-depth", armadillo.coreDepth, "the stiffer core is the body shrunk by this, mm")
      ->capture_default_str();
  a->add_option("--voxel", armadillo.voxel, "voxel edge of the core's distance grid, mm")->capture_default_str();
  a->add_option("--adaptivity", armadillo.adaptivity, "OpenVDB mesh adaptivity of the core in [0, 1]")
      ->capture_default_str();
  a->add_option("--dermis", armadillo.dermis, "dermis thickness under the outer surface, mm")->capture_default_str();
  a->add_option("--feet", armadillo.feet, "nodes this close above the lowest point are rigid, mm")
      ->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-prepare-example", [&] {
    return f->parsed() ? hexflesh::prepare::prepareForehead(forehead) : hexflesh::prepare::prepareArmadillo(armadillo);
  });
}
