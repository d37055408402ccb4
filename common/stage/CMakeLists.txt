# hexflesh_stage: What every stage executable shares: options, the stage cache, the report and the summary.
hexflesh_add_library(hexflesh_stage FOLDER stage
  SOURCES StageCache.cpp StageReport.cpp StageRun.cpp StageSummary.cpp
  PUBLIC hexflesh_grid hexflesh_hdf5 nlohmann_json::nlohmann_json CLI11::CLI11 TBB::tbb)
