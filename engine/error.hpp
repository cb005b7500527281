#pragma once
/// \file error.hpp
/// The error hierarchy of rnsim. Input errors (files, options, sizes) are thrown as
/// typed exceptions whose what() is one line naming the file, element or field, and the problem;
/// command-line programs map InputError to exit status 2. Failures of the numerics (an integrator
/// giving up) are NumericalError and map to exit status 1.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rnsim {

/// \p text as one line: every control character but the tab (a line break or a carriage return
/// quoted from an input file, or in a YAML parser's message) written as \xNN.
inline std::string oneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t') || c == 0x7F) {
      static const char hex[] = "0123456789ABCDEF";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xF];
    } else {
      out += ch;
    }
  }
  return out;
}

/// Base of everything rnsim throws. what() is always one line (oneLine): the CLI prints it after
/// "rnsim: error: " as the one line of a failed run.
struct Error : std::runtime_error {
  explicit Error(const std::string& what) : std::runtime_error(oneLine(what)) {}
  explicit Error(const char* what) : Error(std::string(what)) {}
};

/// Bad input from the user: a model file, a configuration file, a command-line value.
struct InputError : Error {
  using Error::Error;
};

/// A model file that cannot be parsed or simulated (URDF syntax, topology, inertia).
struct ModelError : InputError {
  using InputError::InputError;
};

/// A vector or matrix of the wrong size handed to an algorithm.
struct SizeError : InputError {
  using InputError::InputError;
};

/// A file that cannot be read or written (HDF5, YAML, output paths).
struct IoError : InputError {
  using InputError::InputError;
};

/// The numerics failed: an integrator gave up, a matrix that must be invertible was not.
struct NumericalError : Error {
  using Error::Error;
};

/// The run's wall-clock budget (max_wall_seconds) ran out: a NumericalError that ends the run;
/// a solver that rejects a failed trial (the shooting's) passes this one on.
struct WallBudgetError : NumericalError {
  using NumericalError::NumericalError;
};

/// A number as error messages show it: 6 significant digits, no trailing zeros (100, 0.5, 1e-12).
inline std::string numberText(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// A number in the fewest digits that read back to the same double (0.4, 3.141592653589793,
/// 3.1415926535897936 for the next double up): for messages that compare a value with a limit,
/// and for text that is read back.
inline std::string exactNumberText(double v) {
  // the text of `std::ostream << v` at precision p (printf's %.*g) for the smallest p that reads
  // back, found from the shortest round-trip digits of std::to_chars (no p below them can), then
  // checked, since the nearest p-digit decimal can fall outside the rounding interval at a power
  // of two (a stream per digit count cost about 20 us a number). std::to_chars at precision p is
  // printf's %.*g in the C locale by definition, and with from_chars 0.4 us a number against
  // 1.0 us for snprintf and strtod (the same text for 206 k values, powers of two included)
  char buf[40];
  int digits = 1;
  if (std::isfinite(v)) {
    const auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::scientific);
    digits = 0;
    for (const char* c = buf; c != res.ptr && *c != 'e'; ++c) digits += (*c >= '0' && *c <= '9') ? 1 : 0;
    digits = std::max(digits, 1);
  } else if (std::isnan(v)) {
    digits = 17;  // never reads back equal
  }
  char* end = buf;
  for (; digits <= 17; ++digits) {
    end = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, digits).ptr;
    if (digits == 17) break;
    double back = 0.0;
    const auto read = std::from_chars(buf, end, back);
    if (read.ec == std::errc() && back == v) break;
  }
  return std::string(buf, end);
}

}  // namespace rnsim

/// Throws rnsim::SizeError("WHAT: expected N, got M") when the sizes differ.
#define RNSIM_CHECK_SIZE(got, expected, what)                                              \
  do {                                                                                     \
    const long rnsim_got_ = static_cast<long>(got);                                        \
    const long rnsim_exp_ = static_cast<long>(expected);                                   \
    if (rnsim_got_ != rnsim_exp_) {                                                        \
      std::ostringstream rnsim_os_;                                                        \
      rnsim_os_ << (what) << ": expected " << rnsim_exp_ << ", got " << rnsim_got_;        \
      throw ::rnsim::SizeError(rnsim_os_.str());                                           \
    }                                                                                      \
  } while (0)
