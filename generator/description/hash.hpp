// SHA-256 of a byte string, as 64 lower-case hex digits (FIPS 180-4). Used for the
// description's content hash that the generated files and the manifest carry.
#pragma once

#include <string>
#include <string_view>

namespace ars::gen {

// The SHA-256 digest of `data` (any bytes, embedded NULs included), as 64 lower-case hex
// digits, e.g. sha256_hex("abc") == "ba7816bf...f20015ad".
std::string sha256_hex(std::string_view data);

}  // namespace ars::gen
