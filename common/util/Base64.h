#pragma once
// Base64 (RFC 4648, with padding): binary data inside text files, such as the report viewer's frames,
// which a page opened from file:// can only load as scripts.
#include <cstddef>
#include <string>

namespace hexflesh {

/// The standard base64 text of `bytes` bytes at `data` ('+', '/', '=' padding, no line breaks).
std::string base64Encode(const void* data, std::size_t bytes);

}  // namespace hexflesh
