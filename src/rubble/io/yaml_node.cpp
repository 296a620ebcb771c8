#include "rubble/io/yaml_node.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "rubble/core/error.hpp"

namespace rubble {

namespace {
std::string join_path(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}
} // namespace

YNode YNode::load_file(const std::string& file) {
  try {
    return YNode(YAML::LoadFile(file), std::make_shared<const std::string>(file), "");
  } catch (const YAML::BadFile&) {
    throw InputError(fmt::format("{}: cannot open the file", file));
  } catch (const YAML::ParserException& e) {
    throw InputError(fmt::format("{}:{}:{}: YAML syntax error: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

YNode YNode::load_text(const std::string& text, const std::string& label) {
  try {
    return YNode(YAML::Load(text), std::make_shared<const std::string>(label), "");
  } catch (const YAML::ParserException& e) {
    throw InputError(fmt::format("{}:{}:{}: YAML syntax error: {}", label, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

std::string YNode::where() const {
  const auto m = node_.Mark();
  if (sets_)
    for (const auto& [p, assignment] : *sets_)
      if (path_ == p || path_.rfind(p + ".", 0) == 0 || path_.rfind(p + "[", 0) == 0 ||
          (m.line < 0 && !path_.empty() && p.rfind(path_ + ".", 0) == 0)) // a parent the override created
        return fmt::format("--set '{}': {}", assignment, path_);
  std::string loc = *file_;
  if (m.line >= 0) loc += fmt::format(":{}:{}", m.line + 1, m.column + 1);
  return path_.empty() ? loc : loc + ": " + path_;
}

void YNode::fail(const std::string& message) const { throw InputError(fmt::format("{}: {}", where(), message)); }

bool YNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YNode YNode::at(const std::string& key) const {
  if (!node_.IsMap()) fail(fmt::format("expected a map with key '{}'", key));
  const YAML::Node c = node_[key];
  if (!c || c.IsNull()) fail(fmt::format("missing required key '{}'", key));
  return YNode(c, file_, join_path(path_, key), sets_);
}

std::optional<YNode> YNode::get(const std::string& key) const {
  if (!node_.IsMap()) return std::nullopt;
  const YAML::Node c = node_[key];
  if (!c || c.IsNull()) return std::nullopt;
  return YNode(c, file_, join_path(path_, key), sets_);
}

std::vector<YNode> YNode::items(bool lenient) const {
  std::vector<YNode> out;
  if (node_.IsSequence()) {
    for (std::size_t i = 0; i < node_.size(); ++i)
      out.emplace_back(node_[i], file_, fmt::format("{}[{}]", path_, i), sets_);
    return out;
  }
  if (lenient && (node_.IsScalar() || node_.IsMap())) {
    out.push_back(*this);
    return out;
  }
  fail("expected a list");
}

std::vector<std::string> YNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) fail("expected a map");
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void YNode::allow_keys(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) fail("expected a map (key: value entries)");
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return k == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      YNode(kv.first, file_, join_path(path_, k), sets_).fail(fmt::format("unknown key '{}' (allowed here: {})", k, list));
    }
  }
}

std::string YNode::str() const {
  if (!node_.IsScalar()) fail("expected a single value");
  return node_.Scalar();
}

double YNode::quantity(Dimension d) const {
  if (!node_.IsScalar()) fail(fmt::format("expected a {}{}", dimension_name(d),
                                          d == Dimension::Dimensionless ? "" : fmt::format(" in {}", si_unit(d))));
  try {
    return parse_quantity(node_.Scalar(), d);
  } catch (const std::invalid_argument& e) {
    fail(fmt::format("expected a {}: {}", dimension_name(d), e.what()));
  }
}

long long YNode::integer() const {
  const double v = number();
  if (v != std::floor(v) || std::fabs(v) > 9.0e15) fail(fmt::format("expected a whole number, got '{}'", str()));
  return static_cast<long long>(v);
}

bool YNode::boolean() const {
  const std::string s = str();
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  fail(fmt::format("expected true or false, got '{}'", s));
}

Vec3 YNode::vec3(Dimension d) const {
  if (!node_.IsSequence() || node_.size() != 3) fail(fmt::format("expected a list of three values [x, y, z] in {}", si_unit(d)));
  const auto it = items();
  return {it[0].quantity(d), it[1].quantity(d), it[2].quantity(d)};
}

std::vector<double> YNode::quantities(Dimension d) const {
  std::vector<double> out;
  for (const auto& i : items()) out.push_back(i.quantity(d));
  return out;
}

double YNode::quantity(const std::string& key, Dimension d, double def) const {
  auto c = get(key);
  return c ? c->quantity(d) : def;
}

std::string YNode::str(const std::string& key, const std::string& def) const {
  auto c = get(key);
  return c ? c->str() : def;
}

std::string apply_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set '{}': expected path.to.key=value", assignment));
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t s = 0;
  while (true) {
    const auto dot = path.find('.', s);
    parts.push_back(path.substr(s, dot == std::string::npos ? std::string::npos : dot - s));
    if (dot == std::string::npos) break;
    s = dot + 1;
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("--set '{}': value is not valid YAML: {}", assignment, e.msg));
  }
  // walk with fresh handles: yaml-cpp nodes alias, so assignment through a copy edits the tree
  std::vector<YAML::Node> chain{root};
  std::string set_path;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& p = parts[k];
    if (p.empty()) throw InputError(fmt::format("--set '{}': empty key in the path", assignment));
    YAML::Node cur = chain.back();
    const bool last = k + 1 == parts.size();
    if (cur.IsSequence()) {
      char* end = nullptr;
      const unsigned long idx = std::strtoul(p.c_str(), &end, 10);
      if (*end != '\0' || idx >= cur.size())
        throw InputError(fmt::format("--set '{}': '{}' is not an index of the list at '{}' (it has {} items)",
                                     assignment, p, fmt::join(parts.begin(), parts.begin() + static_cast<long>(k), "."),
                                     cur.size()));
      set_path += fmt::format("[{}]", idx);
      if (last) cur[idx] = parsed;
      else chain.push_back(cur[idx]);
    } else {
      if (!cur.IsMap() && !cur.IsNull() && cur.IsDefined())
        throw InputError(fmt::format("--set '{}': '{}' is a value, not a map", assignment,
                                     fmt::join(parts.begin(), parts.begin() + static_cast<long>(k), ".")));
      set_path += (set_path.empty() ? "" : ".") + p;
      if (last) cur[p] = parsed;
      else {
        if (!cur[p]) cur[p] = YAML::Node(YAML::NodeType::Map);
        chain.push_back(cur[p]);
      }
    }
  }
  return set_path;
}

} // namespace rubble
