# The merge of chunked runs against the unchunked run, and the Snakemake workflow of pipelines/.
hexflesh_add_test(test_pipeline
  SOURCES MergeChunksTest.cpp PipelineTest.cpp
  LIBS hexflesh_common)
# The tests run the stage executables; assemble and simulate only for the whole-pipeline tests, which
# need them built too.
foreach(stage voxelise layers fibres boundary merge bind assemble simulate)
  if(TARGET hexflesh-${stage})
    add_dependencies(test_pipeline hexflesh-${stage})
  endif()
endforeach()

# The single-machine Slurm cluster (root only; prints SKIPPED and counts as skipped elsewhere).
add_test(NAME pipeline.SlurmCluster
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(pipeline.SlurmCluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
