#pragma once
/// \file cli_util.hpp
/// Small helpers of the command-line program: argv normalisation (lists are parsed by the
/// option table, planning/options.hpp).
#include <string>
#include <vector>

namespace rnsim::cli {

/// Rewrites "--opt -0.5,0.2" into "--opt=-0.5,0.2" so that a value starting with a minus sign is
/// not taken for an option (CLI11 otherwise reads "-0.5,0.2" as a short flag).
std::vector<std::string> joinNegativeValues(int argc, char** argv);

}  // namespace rnsim::cli
