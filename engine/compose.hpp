#pragma once
/// \file compose.hpp
/// Model composition: a YAML file names a base (a body given by its mass and inertia, or a base
/// URDF) and the arm URDFs mounted on it; composeUrdf turns it into ONE URDF text, which the URDF
/// parser reads like any other (fixed-joint merging, warnings and checks stay the one code path).
/// Each arm's root link hangs from its parent link of the base on a fixed joint at the mount
/// pose; every link and joint name of the arm gets the arm's prefix. Only <link> and <joint>
/// elements are taken, without <visual> and <collision>. Schema and example: docs/models.md.
#include <string>

#include "engine/model.hpp"
#include "engine/urdf.hpp"

namespace rnsim {

/// True for a composition file: the name ends in .yaml or .yml (any case).
bool isCompositionFile(const std::string& path);

/// The URDF text the composition file describes; paths in it are relative to its directory.
/// Throws InputError / ModelError / IoError with one line "FILE: key 'arms[1].mount.xyz':
/// problem" (a problem inside an arm's file names that file too). The text is not checked as a
/// model: parseUrdfString does that.
std::string composeUrdf(const std::string& yaml_path);

/// Loads a model file of either kind: a composition file (isCompositionFile) is composed and
/// parsed (Model::source is the YAML path, Model::urdf_text the composed URDF; a parser message
/// gives a line of the composed text, which `rnsim compose` writes out); anything else is read
/// by parseUrdfFile.
Model loadModelFile(const std::string& path, const UrdfOptions& options = {});

}  // namespace rnsim
