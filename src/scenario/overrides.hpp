// World overrides (private to the scenario module): dotted key paths into a world's YAML tree, the
// `extends:`/`set:` world form, and moving diagnostics about overridden values to where they were set.
#pragma once
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::scenario::detail {

// A chain of `extends:` files can be this deep (a guard against long accidental chains).
inline constexpr int kMaxExtendsDepth = 16;

// yaml-cpp's parse of a world file's text, with its errors as InputError at file:line:col.
YAML::Node LoadWorldYaml(const std::string& text, const std::string& path);

// A world file after following its `extends:` chain and applying every override to the base's tree.
struct ResolvedWorld {
  std::string base_file;            // the world whose keys and folder the run uses
  std::string base_text;
  YAML::Node root;                  // the base's tree with the overrides applied
  std::vector<Override> overrides;  // in the order applied: the innermost `set:` first, `extra` last
  bool changed = false;             // an `extends:` was followed or an override applied
};
ResolvedWorld ResolveWorld(const std::string& text, const std::string& path, const std::vector<Override>& extra);

// The resolved world as one YAML document (values exact, comments gone), headed by what made it.
std::string ResolvedText(const ResolvedWorld& world);

// `where` (a key's place in the base world) re-pointed at the override that set that key, if one did.
SourceLocation RelocateToOverride(const SourceLocation& where, const std::string& base_file, const std::vector<Override>& overrides);

// Diagnostics about a key an override set (or a key inside it) re-pointed at the override's place.
Diagnostics RelocateToOverrides(const Diagnostics& diags, const std::string& base_file, const std::vector<Override>& overrides);

}  // namespace formsim::scenario::detail
