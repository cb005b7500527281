#pragma once
/// \file urdf.hpp
/// URDF loader (tinyxml2 for the XML, rnsim for the semantics). The root link is the
/// free-floating base; fixed joints are merged into their parent body with the inertia combined
/// exactly; geometry is ignored. Accepted oddities go to Model::warnings; what cannot be
/// simulated throws ModelError with one line "FILE:LINE: element 'name': problem".
#include <map>
#include <string>

#include "engine/model.hpp"

namespace rnsim {

/// How a URDF becomes a model, beyond its text.
struct UrdfOptions {
  /// joints locked at a value (rad or m): each becomes a fixed joint at that position and is
  /// merged into its parent body like any fixed joint (Model::locked records them); a joint that
  /// mimics a locked one is locked with it
  std::map<std::string, double> locked;
};

/// Loads a URDF file. Throws ModelError (unreadable file, bad XML, bad model).
Model parseUrdfFile(const std::string& path, const UrdfOptions& options = {});

/// Loads URDF text; \param source names it in error messages.
Model parseUrdfString(const std::string& text, const std::string& source = "<string>",
                      const UrdfOptions& options = {});

}  // namespace rnsim
