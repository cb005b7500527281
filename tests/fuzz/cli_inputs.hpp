#pragma once
/// \file cli_inputs.hpp
/// An input file taken through the calls `rnsim` makes for it, in process, and the outcome judged
/// by rnsim's contract for bad input: it loads, or it throws one of rnsim's input error classes
/// (engine/error.hpp) with a one-line message, which the CLI prints and exits 2 with. Anything
/// else (another exception type, std::bad_alloc, NumericalError, a message of several lines) is a
/// finding; a crash or a hang is caught by the fuzz driver (tests/fuzz/fuzz_inputs.cpp).
/// Used by the fuzz driver and by the regression test of the bad-input corpus
/// (tests/unit/bad_input_test.cpp, tests/bad_input/).
#include <optional>
#include <string>

namespace rnsim::fuzz {

enum class InputKind {
  Urdf,     ///< a URDF file, as --model: loadModelFile (parse + finalize)
  Compose,  ///< a composition file: compositionSources, then loadModelFile (compose + parse)
  Plan,     ///< a plan configuration: readYamlConfig, applyPlanValues, the file checks, the model
            ///< loaded, PlanConfig::validate and resolvedFor (everything before the plan runs)
};

const char* kindName(InputKind kind);
std::optional<InputKind> kindFromName(const std::string& name);

/// Runs the CLI's calls for `path`; throws what they throw. A plan without out: gets
/// scratch_dir/out.h5 (as `--out` on the command line), which must not exist.
void loadLikeCli(InputKind kind, const std::string& path, const std::string& scratch_dir);

struct Outcome {
  enum Category { Accepted, Refused, Finding } category = Accepted;
  std::string type;     ///< the exception's type ("rnsim::ModelError"), "" when accepted
  std::string message;  ///< its what()
  std::string problem;  ///< for a finding: why it breaks the contract
};

/// loadLikeCli, judged.
Outcome judge(InputKind kind, const std::string& path, const std::string& scratch_dir);

}  // namespace rnsim::fuzz
