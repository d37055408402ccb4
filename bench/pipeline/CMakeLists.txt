# The pipeline benchmark (bench_pipeline.sh) drives pipelines/hexflesh; this writes its scenes.
add_executable(bench_write_scene write_scene.cpp)
target_link_libraries(bench_write_scene PRIVATE hexflesh_bench_scenes CLI11::CLI11)
