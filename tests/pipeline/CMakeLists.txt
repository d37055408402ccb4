# The merge of chunked runs against the unchunked run, and the Snakemake workflow of pipelines/. The
# tests run the stage executables; assemble and simulate only for the whole-pipeline tests.
hexflesh_add_test(test_pipeline LABEL pipeline
  SOURCES MergeChunksTest.cpp PipelineTest.cpp
  LIBS OpenVDB::openvdb
  NEEDS hexflesh-voxelise hexflesh-layers hexflesh-fibres hexflesh-boundary hexflesh-merge hexflesh-bind
        hexflesh-assemble hexflesh-simulate)

# The single-machine Slurm cluster (root only; prints SKIPPED and counts as skipped elsewhere).
add_test(NAME pipeline.SlurmCluster
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(pipeline.SlurmCluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS pipeline)
