#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pickcell {

// Standard base64 (RFC 4648, '=' padding, whitespace ignored). nullopt on any
// other character or a bad length: a corrupt file must not decode silently.
std::optional<std::vector<uint8_t>> decodeBase64(const std::string& text);

}  // namespace pickcell
