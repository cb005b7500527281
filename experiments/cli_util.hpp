#pragma once
/// \file cli_util.hpp
/// Small helpers of the command-line program: argv normalisation (lists are parsed by the
/// option table, planning/options.hpp), the checks that keep a run from destroying a result
/// (an output that is one of the inputs, an existing output without --force), suggestions for
/// misspelt names, and the version text.
#include <string>
#include <vector>

namespace rnsim::cli {

/// Rewrites "--opt -0.5,0.2" into "--opt=-0.5,0.2" so that a value starting with a minus sign is
/// not taken for an option (CLI11 otherwise reads "-0.5,0.2" as a short flag).
std::vector<std::string> joinNegativeValues(int argc, char** argv);

/// Throws InputError "--opt: empty value" for the first "--opt=" (an option spelt with '=' and
/// nothing after it), which CLI11 would otherwise complete with the next argument.
void rejectEmptyValues(const std::vector<std::string>& args);

/// A file a command reads: where it was named ("--plan", "run.yaml: key 'model'", "a URDF named
/// by --model sat.yaml") and its path.
struct InputFile {
  std::string where, path;
};

/// An input file must be readable before any work is done: throws IoError "WHERE: PATH: cannot
/// open the WHAT" when it is missing, unreadable or a directory.
void checkInputFile(const std::string& path, const std::string& where, const std::string& what);

/// Checks the output path `out` (named at `where`, e.g. "--out") before any work:
/// - its directory exists and is writable, and out is not a directory;
/// - it is none of the inputs: the same file, also through a symbolic or hard link (st_dev and
///   st_ino of out, its directory resolved with realpath, against each existing input's);
/// - it does not exist, unless force (the message names force_spelling: "--force", or Python's
///   "force=True").
/// Throws IoError "WHERE: OUT: problem".
void checkOutputFile(const std::string& out, const std::string& where, const std::vector<InputFile>& inputs,
                     bool force, const std::string& force_spelling = "--force");

/// The files a composition file reads besides itself (base.urdf, arms[i].urdf, resolved against
/// its directory); none when it cannot be read (the composer reports that).
std::vector<std::string> compositionSources(const std::string& yaml_path);

/// A path from a file at `file` (a config file): relative paths are taken relative to that file's
/// directory ("dir/run.yaml", "x.h5" -> "dir/x.h5"); absolute paths, and paths of a file without
/// a directory part, are returned unchanged.
std::string relativeToFileOf(const std::string& file, const std::string& path);

/// The restricted Damerau-Levenshtein distance (insertions, deletions, substitutions and
/// transpositions of neighbours each count 1).
std::size_t editDistance(const std::string& a, const std::string& b);
/// The candidate closest to word when it is close enough to be a likely misspelling (distance at
/// most max(1, length / 3), leading dashes not counted; the first of equally close ones); ""
/// when none is.
std::string closestName(const std::string& word, const std::vector<std::string>& candidates);
/// The hint after "unknown key 'KEY'" of a config file: " (YAML keys use underscores:
/// 'max_segments')" for a key of keys spelt with dashes, " (did you mean 'max_segments'?)" for
/// one closestName finds within 2 edits, "" otherwise.
std::string keySuggestion(const std::string& key, const std::vector<std::string>& keys);

/// "rnsim VERSION (git REVISION)" and one line per library the binary was built with, from their
/// version macros: SUNDIALS, HDF5, Eigen, tinyxml2, yaml-cpp (the last from its CMake package:
/// yaml-cpp has no version macro).
std::string versionText();

}  // namespace rnsim::cli
