#pragma once
/// \file yaml_key.hpp
/// A YAML mapping key as text. yaml-cpp's as<std::string>() throws its own TypedBadConversion for
/// a key that is a list or a mapping ("[a]: 1", "{a: 1}: 2", "? [a, b]"), which is not one of
/// rnsim's error classes; the readers of configuration and composition files take keys through
/// this instead.
#include <yaml-cpp/yaml.h>

#include <string>

#include "engine/error.hpp"

namespace rnsim {

/// The key's text; InputError "WHERE:LINE: a key must be a name, not a list or a mapping" when it
/// is not a scalar (a null key, "~" or nothing, likewise).
inline std::string yamlKeyText(const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar())
    throw InputError(where + ":" + std::to_string(key.Mark().line + 1) +
                     ": a key must be a name, not a list or a mapping");
  return key.Scalar();
}

}  // namespace rnsim
