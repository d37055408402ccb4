#pragma once
// The centre-line file of a tube muscle (hexflesh-fit-muscle --centre-line; docs/stages/fit-muscle.md):
// a text file of one "x y z" (mm) per line, from one end of the muscle to the other.
#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh {

/// Parses centre-line text: one point "x y z" (three finite numbers, mm) per line; '#' starts a comment
/// to the end of the line; lines holding only blanks and comments are skipped. `source` (the file's path)
/// starts every error message.
/// Throws Error naming the source and the line ("<source>:<line>: ...") for a line that is not three
/// finite numbers, and naming the source for fewer than 2 points.
std::vector<Eigen::Vector3d> parseCentreLine(const std::string& text, const std::string& source);

/// Reads and parses a centre-line file. Throws Error naming the path if it cannot be opened, is a
/// directory, or is larger than maxCentreLineFileBytes (this stops a device such as /dev/zero from
/// filling memory); then as parseCentreLine.
std::vector<Eigen::Vector3d> readCentreLine(const std::filesystem::path& path);
constexpr std::size_t maxCentreLineFileBytes = std::size_t(16) << 20;

}  // namespace hexflesh
