# hexflesh_util: Logging, errors, hashing, atomic outputs and the main() wrapper: what every executable uses.
hexflesh_add_library(hexflesh_util FOLDER util
  SOURCES AtomicOutput.cpp Hash.cpp Log.cpp RunMain.cpp
  PUBLIC fmt::fmt-header-only Threads::Threads)
