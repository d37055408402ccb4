#pragma once
#include <filesystem>
#include <iosfwd>
#include <string>

#include "hexflesh/nurbs/NurbsSurface.h"
#include "hexflesh/nurbs/NurbsVolume.h"

namespace hexflesh {

/// Reads a muscle surface in the hexflesh NURBS text format (docs/nurbs-format.md) and validates it.
/// Throws Error "<file>:<line>: muscle '<name>': <defect>" naming the line of the knot vector or
/// control point at fault (or the header line) for: syntax errors, a knot vector whose length is not
/// count + degree + 1, decreasing knots, non-positive weights, a net not closed along its closed
/// direction, and every other defect of findNurbsSurfaceDefect.
/// @param[in] path  the .nurbs file
/// @return the surface, name taken from the file's `name` line
NurbsSurface readNurbsSurface(const std::filesystem::path& path);

/// As readNurbsSurface(path), from a stream; `sourceName` stands for the file name in messages.
NurbsSurface readNurbsSurface(std::istream& input, const std::string& sourceName);

/// Writes a surface in the same format, every number with 17 significant digits so that reading it
/// back gives the identical surface. Validates first (Error naming the muscle and the defect) and writes
/// through a temporary file renamed into place, so a failure leaves no partial file.
void writeNurbsSurface(const NurbsSurface& surface, const std::filesystem::path& path);

/// As writeNurbsSurface(surface, path), to a stream, without the validation.
void writeNurbsSurface(const NurbsSurface& surface, std::ostream& output);

/// Reads a muscle's NURBS file of either form (docs/nurbs-format.md): a tube surface
/// (`hexflesh-nurbs-surface`), made into its volume by makeNurbsVolumeFromSurface, or a volume
/// (`hexflesh-nurbs-volume`, as hexflesh-fit-muscle writes for sheets, rings and fans). Errors as
/// readNurbsSurface's; a volume's defects (checkNurbsVolume) name its `degrees` line.
NurbsVolume readNurbsMuscleVolume(const std::filesystem::path& path);

/// As readNurbsMuscleVolume(path), from a stream; `sourceName` stands for the file name in messages.
NurbsVolume readNurbsMuscleVolume(std::istream& input, const std::string& sourceName);

/// Writes a volume in the volume form, every number with 17 significant digits (control points as
/// x y z and weight, not homogeneous); validates first and writes through a temporary file.
void writeNurbsVolume(const NurbsVolume& volume, const std::filesystem::path& path);

/// As writeNurbsVolume(volume, path), to a stream, without the validation.
void writeNurbsVolume(const NurbsVolume& volume, std::ostream& output);

}  // namespace hexflesh
