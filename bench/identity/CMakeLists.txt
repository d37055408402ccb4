# The identity check of a redesign (record_outputs.sh, compare_outputs.sh): this prints a digest of
# every grid's values, since OpenVDB files differ byte for byte between two writes of the same grids.
add_executable(bench_grid_digest grid_digest.cpp)
target_link_libraries(bench_grid_digest PRIVATE OpenVDB::openvdb)
