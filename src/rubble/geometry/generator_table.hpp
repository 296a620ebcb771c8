#pragma once
/// \file
/// The generators of generators.hpp by name, for scenarios: each generator's parameters with
/// their kind, default (or required) and a one-line description, and generate(), which
/// checks a set of already converted (SI) values against the table and calls the generator.
/// docs/scenario.md shows generators_markdown() (a test keeps the two equal).
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "rubble/core/vec3.hpp"
#include "rubble/geometry/generators.hpp"

namespace rubble {

enum class ParamKind {
  Length,     ///< double [m]
  Angle,      ///< double [rad]
  Number,     ///< double, dimensionless ("60 %" works)
  Count,      ///< long long
  Boolean,    ///< bool
  String,     ///< std::string
  StringList, ///< std::vector<std::string>
  Vec3Length, ///< Vec3 [m]
};

/// One value of a generator parameter; the alternative follows the kind (see ParamKind).
using ParamValue = std::variant<double, long long, bool, std::string, std::vector<std::string>, Vec3>;

struct ParamDef {
  std::string name;
  ParamKind kind;
  std::optional<ParamValue> default_value; ///< nullopt: required
  std::string doc;                         ///< one line
  std::vector<std::string> choices;        ///< String, StringList: the allowed words (empty: any)
};

struct GeneratorDef {
  std::string name;
  std::string doc; ///< one line: what it makes and its frame
  std::vector<ParamDef> params;
};

/// Parameter values by name, in SI.
struct GeneratorArgs {
  std::map<std::string, ParamValue> values;
  GeneratorArgs& set(const std::string& name, ParamValue v) {
    values[name] = std::move(v);
    return *this;
  }
};

/// Every generator, in the order of the documentation.
const std::vector<GeneratorDef>& generator_table();

/// The generator called `name`, or nullptr.
const GeneratorDef* find_generator(const std::string& name);

/// The generators' names, comma separated, for messages.
std::string generator_names();

/// "length", "angle", "count", "boolean", "string", "list of strings", "[x, y, z] length".
const char* param_kind_name(ParamKind k);

/// `v` as a scenario would write it ("0.5 m", "48", "true", "[xmin, top]", "[1, 2, 3] m").
std::string format_param_value(ParamKind k, const ParamValue& v);

/// The variant alternative that holds values of kind `k`.
bool holds_kind(ParamKind k, const ParamValue& v);

/// Makes the mesh of generator `type` from `args` (SI values), defaults filled in from the
/// table. Throws InputError for an unknown generator (listing the known ones), and
/// ParameterError for an unknown parameter (listing the allowed ones), a missing required one,
/// a value of the wrong kind or outside its choices, and any range check of the generator.
TriangleMesh generate(const std::string& type, const GeneratorArgs& args);

/// The table as markdown, one section per generator (the block in docs/scenario.md).
std::string generators_markdown();

} // namespace rubble
