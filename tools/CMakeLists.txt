# Programs that prepare example inputs (meshes, model descriptions) from third-party data; one folder
# per program (tools/<program>/main.cpp and its CMakeLists.txt). They are not pipeline stages.
hexflesh_add_subfolders()
