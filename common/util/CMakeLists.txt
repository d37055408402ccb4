# hexflesh_util: Logging, errors, hashing, base64, plain decimals, the PC2 header, bounded text input, atomic outputs, stage manifests and locks, write failures and the main() wrapper: what every executable uses.
hexflesh_add_library(hexflesh_util FOLDER util
  SOURCES AtomicOutput.cpp Base64.cpp Hash.cpp Log.cpp PlainDecimal.cpp ReadTextFile.cpp RunMain.cpp StageLock.cpp StageManifest.cpp WriteFailure.cpp
  PUBLIC fmt::fmt-header-only Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
