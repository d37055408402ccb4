#pragma once
// The viewer's fixed files (page, style, its script and three.js), carried inside the executable so
// that it writes them wherever it is installed. The .cpp is generated at build time from
// stages/report/viewer/ and the three.js bundle (stages/report/CMakeLists.txt).
#include <string_view>
#include <vector>

namespace hexflesh::report {

struct EmbeddedFile {
  const char* name;       ///< path relative to the report folder
  std::string_view text;  ///< contents
};

/// viewer.html, viewer/viewer.css, viewer/viewer.js and viewer/three.js.
const std::vector<EmbeddedFile>& viewerAssets();

}  // namespace hexflesh::report
