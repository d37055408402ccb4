#pragma once
#include <cstddef>
#include <filesystem>
#include <string>

namespace hexflesh {

/// The whole of a small input file (a scenario, a centre line), read in blocks and refused once it passes
/// `maxBytes`, so that a device such as /dev/zero or a huge file given by mistake ends in an error, not
/// in memory exhaustion. `kind` names the file in the messages ("scenario", "centre line"), `holds`
/// says what such a file holds ("a few lines of JSON"). Throws Error naming the path when it is a
/// directory, cannot be opened or read, or is larger than `maxBytes`.
std::string readTextFile(const std::filesystem::path& path, const std::string& kind, std::size_t maxBytes,
                         const std::string& holds);

}  // namespace hexflesh
