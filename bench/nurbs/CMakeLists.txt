add_executable(bench_nurbs main.cpp)
target_link_libraries(bench_nurbs PRIVATE hexflesh_nurbs hexflesh_fit_muscle hexflesh_bench_scenes TBB::tbb CLI11::CLI11)
