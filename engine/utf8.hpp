#pragma once
/// \file utf8.hpp
/// Where a text stops being valid UTF-8, for the readers that must refuse it (URDF text, whose
/// names end up in HDF5 files) and the HDF5 layer that writes UTF-8 strings.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace rnsim {

/// The first offender in text: a NUL byte, or the lead byte of a sequence that is not valid
/// UTF-8 (a stray continuation byte, a cut or broken sequence, an overlong form, a surrogate, a
/// code point beyond U+10FFFF).
struct Utf8Problem {
  std::size_t at = std::string::npos;  ///< its byte offset; npos: the text is fine
  bool nul = false;                    ///< a NUL byte (else invalid UTF-8)
  explicit operator bool() const { return at != std::string::npos; }
};

inline Utf8Problem utf8Problem(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    // eight ASCII bytes without NUL at a time (URDF and YAML text is nearly all ASCII)
    for (std::uint64_t w; i + 8 <= n; i += 8) {
      std::memcpy(&w, p + i, 8);
      constexpr std::uint64_t ones = 0x0101010101010101u, highs = 0x8080808080808080u;
      if ((w & highs) != 0 || ((w - ones) & ~w & highs) != 0) break;  // a byte >= 0x80, or a zero byte
    }
    if (i >= n) break;
    const unsigned c = p[i];
    if (c == 0) return {i, true};
    if (c < 0x80) {
      ++i;
      continue;
    }
    // expected length and smallest code point for this lead byte
    std::size_t len = 0;
    unsigned long cp = 0, min = 0;
    if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    } else {
      return {i, false};
    }
    if (i + len > n) return {i, false};
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return {i, false};
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return {i, false};
    i += len;
  }
  return {};
}

}  // namespace rnsim
