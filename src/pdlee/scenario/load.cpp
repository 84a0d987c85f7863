// YAML -> Scenario with validation against the schema table (schema.cpp).
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "pdlee/dem/aim.hpp"
#include "pdlee/dem/contact_law.hpp"
#include "pdlee/geometry/regions.hpp"
#include "pdlee/geometry/shapes.hpp"
#include "pdlee/render/render.hpp"
#include "pdlee/scenario/scenario.hpp"
#include "pdlee/scenario/schema.hpp"

namespace pdlee {

int Scenario::material_index(const std::string& n) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

// Edit distance counting a swap of two neighbouring letters as one edit ("cms" -> "csm").
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev2(b.size() + 1), prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& options) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const auto& o : options) {
    size_t d = edit_distance(word, o);
    if (d < best_d) {
      best_d = d;
      best = o;
    }
  }
  std::string list;
  for (size_t i = 0; i < options.size(); ++i) list += (i ? ", " : "") + options[i];
  if (!best.empty() && best_d < word.size() && best_d <= std::max<size_t>(1, word.size() / 3))
    return fmt::format("; did you mean '{}'? (allowed: {})", best, list);
  return fmt::format(" (allowed: {})", list);
}

// Shortest text that reads back as the same double, so that resolved.yaml reproduces a run bit for bit.
std::string fmt_si(double v) { return fmt::format("{}", v); }

// An example value for messages about a key of this dimension.
std::string example_of(const Dimension& d) {
  if (d == dim::length) return "'2 mm'";
  if (d == dim::time) return "'20 us'";
  if (d == dim::velocity) return "'70 m/s'";
  if (d == dim::density) return "'1400 kg/m^3'";
  if (d == dim::pressure) return "'7 GPa'";
  if (d == dim::fracture_energy) return "'150 J/m^2'";
  if (d == dim::micromodulus) return "'1.6e22 N/m^6'";
  if (d == dim::none) return "0.25";
  return fmt::format("a number with unit {}", d.str());
}

class Loader;

// Reads one YAML map against the schema, remembering which keys were used.
class MapReader {
 public:
  // `anchor` is where the key naming this map is (errors about the map as a whole, such as a
  // missing required key, point there); empty for the top level and for list elements.
  MapReader(Loader& l, YAML::Node node, std::string path, std::string pattern, YAML::Node out,
            SourceLocation anchor = {})
      : l_(l),
        node_(std::move(node)),
        path_(std::move(path)),
        pattern_(std::move(pattern)),
        out_(std::move(out)),
        anchor_(std::move(anchor)) {
    check_keys();
  }

  [[nodiscard]] bool has(const std::string& k) const { return node_[k] && !node_[k].IsNull(); }
  [[nodiscard]] SourceLocation where(const std::string& k = "") const;
  [[nodiscard]] std::string path_of(const std::string& k) const { return key_path(k); }
  [[nodiscard]] SourceLocation key_where(const std::string& k) const;  // the key itself, not its value
  [[noreturn]] void fail(const std::string& k, const std::string& msg) const;

  std::optional<double> opt_quantity(const std::string& k);
  double quantity(const std::string& k) { return must(k, opt_quantity(k)); }
  std::vector<double> quantity_list(const std::string& k);  // one quantity or a list of them
  std::optional<double> opt_number(const std::string& k);
  double number(const std::string& k) { return must(k, opt_number(k)); }
  long integer(const std::string& k);
  bool boolean(const std::string& k);
  std::optional<std::string> opt_string(const std::string& k);
  std::string enumeration(const std::string& k);
  std::optional<Vec3> opt_vec3(const std::string& k);
  Vec3 vec3(const std::string& k) { return must(k, opt_vec3(k)); }
  // A required direction: a vector, refused when zero, returned normalised.
  Vec3 direction(const std::string& k) {
    const Vec3 v = vec3(k);
    if (norm(v) == 0) fail(k, k + " must not be zero");
    return normalized(v);
  }
  std::vector<std::string> string_list(const std::string& k);
  std::optional<YAML::Node> raw(const std::string& k);

  MapReader map(const std::string& k);
  std::vector<MapReader> list(const std::string& k);
  std::vector<std::pair<std::string, MapReader>> named_maps();  // for "materials.*"
  void finish();                                                // unknown keys -> error with "did you mean"

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] YAML::Node out() const { return out_; }
  void set_out(const std::string& k, const std::string& v) { out_[k] = v; }
  void set_out(const std::string& k, Vec3 v) {
    YAML::Node o;
    for (int i = 0; i < 3; ++i) o.push_back(fmt_si(v[i]));
    o.SetStyle(YAML::EmitterStyle::Flow);
    out_[k] = o;
  }

 private:
  template <class T>
  T must(const std::string& k, std::optional<T> v) {
    if (!v) fail(k, "required key is missing");
    return *v;
  }
  const KeySpec& spec(const std::string& k) const;
  YAML::Node value_node(const std::string& k, const KeySpec& s);
  std::string key_path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  std::string key_pattern(const std::string& k) const { return pattern_.empty() ? k : pattern_ + "." + k; }
  double check_range(const std::string& k, const KeySpec& s, double v, const YAML::Node& n);
  // Keys must be plain words, given once, and (unless the map holds user names) known to the
  // schema. Checked before any value is read, so that a misspelt required key is reported as
  // unknown with a suggestion rather than as missing.
  void check_keys() const;
  [[nodiscard]] std::vector<std::string> allowed_keys() const;

  Loader& l_;
  YAML::Node node_;
  std::string path_, pattern_;
  YAML::Node out_;
  SourceLocation anchor_;
  std::set<std::string> used_;
};

// True when n is tree or one of its descendants (the same node, not an equal one).
bool holds(const YAML::Node& tree, const YAML::Node& n) {
  if (tree.is(n)) return true;
  if (tree.IsMap()) {
    for (auto it = tree.begin(); it != tree.end(); ++it)
      if (holds(it->first, n) || holds(it->second, n)) return true;
  } else if (tree.IsSequence()) {
    for (const auto& c : tree)
      if (holds(c, n)) return true;
  }
  return false;
}

class Loader {
 public:
  std::string file;
  std::map<std::string, std::string> overridden;  // concrete key path -> the path as given to --set
  // The trees read from included files: their nodes' marks are lines of those files.
  std::vector<std::pair<YAML::Node, std::string>> included;
  [[nodiscard]] std::string file_of(const YAML::Node& n) const {
    if (n)
      for (const auto& [tree, f] : included)
        if (holds(tree, n)) return f;
    return file;
  }
  SourceLocation loc(const YAML::Node& n, const std::string& path) const {
    SourceLocation s;
    s.file = file_of(n);
    if (auto it = overridden.find(path); it != overridden.end()) {
      s.origin = "--set " + it->second;
      return s;
    }
    if (n && n.Mark().line >= 0) {
      s.line = n.Mark().line + 1;
      s.column = n.Mark().column + 1;
    }
    return s;
  }
};

SourceLocation MapReader::key_where(const std::string& k) const {
  if (node_.IsMap())
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == k) {
        SourceLocation s = l_.loc(it->first, key_path(k));
        if (s.line > 0 || !s.origin.empty()) return s;
      }
  if (node_[k]) {
    SourceLocation s = l_.loc(node_[k], key_path(k));
    if (s.line > 0 || !s.origin.empty()) return s;
  }
  return where();
}

SourceLocation MapReader::where(const std::string& k) const {
  auto known = [](const SourceLocation& s) { return s.line > 0 || !s.origin.empty(); };
  if (!k.empty() && node_[k]) {
    // A key without a value ("time:") is located at the key, and so is a list or map value, which
    // may begin lines below its key.
    if (!node_[k].IsScalar()) return key_where(k);
    SourceLocation s = l_.loc(node_[k], key_path(k));
    if (known(s)) return s;
  }
  if (known(anchor_)) return anchor_;
  return l_.loc(node_, path_);
}

void MapReader::fail(const std::string& k, const std::string& msg) const {
  throw InputError(where(k), k.empty() ? path_ : key_path(k), msg);
}

std::vector<std::string> MapReader::allowed_keys() const {
  std::vector<std::string> allowed;
  for (const auto* c : children_of(pattern_)) {
    auto name = c->path.substr(pattern_.empty() ? 0 : pattern_.size() + 1);
    if (name != "*") allowed.push_back(name);
  }
  return allowed;
}

void MapReader::check_keys() const {
  if (!node_.IsMap()) return;
  const bool user_names = find_key(pattern_.empty() ? "*" : pattern_ + ".*") != nullptr;
  const auto allowed = allowed_keys();
  std::map<std::string, YAML::Mark> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar() || key.Scalar().empty()) {
      SourceLocation s = l_.loc(key, path_);
      if (s.line == 0) s = where();
      throw InputError(s, path_.empty() ? std::string() : path_,
                       user_names ? "names must be plain words (a YAML scalar), not empty, a list or a map"
                                  : "keys must be plain words (a YAML scalar), not empty, a list or a map");
    }
    const std::string k = key.Scalar();
    if (auto [prev, fresh] = seen.emplace(k, key.Mark()); !fresh)
      throw InputError(
          l_.loc(key, key_path(k)), key_path(k),
          prev->second.line >= 0
              ? fmt::format("given twice (first at line {}); YAML would silently keep only one", prev->second.line + 1)
              : "given twice; YAML would silently keep only one");
    if (!user_names && std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw InputError(l_.loc(key, key_path(k)), key_path(k), "unknown key" + did_you_mean(k, allowed));
  }
}

const KeySpec& MapReader::spec(const std::string& k) const {
  const KeySpec* s = find_key(key_pattern(k));
  if (!s) throw std::logic_error("schema lacks key " + key_pattern(k));
  return *s;
}

YAML::Node MapReader::value_node(const std::string& k, const KeySpec& s) {
  used_.insert(k);
  if (has(k)) return node_[k];
  if (s.required)
    fail(k, fmt::format("{} ({})", node_[k] ? "required key has no value" : "required key is missing", s.help));
  if (s.default_value.empty()) return YAML::Node();
  return YAML::Load(s.default_value);
}

double MapReader::check_range(const std::string& k, const KeySpec& s, double v, const YAML::Node& n) {
  auto bad = [&](const char* rel, double b) {
    // Show the value as written; add the SI value when a unit prefix changed the number.
    std::string shown = fmt::format("{:g}", v);
    if (n && n.IsScalar()) {
      const std::string text = n.Scalar();
      const std::string number = text.substr(0, text.find_first_of(" \t"));
      shown = text;
      if (number != text && number != fmt::format("{:g}", v))
        shown += fmt::format(" (= {:g} {} in SI)", v, s.dimension.str());
    }
    const bool with_unit = b != 0 && !(s.dimension == dim::none);
    // a bare number is an angle in radians: `angle: 45` was meant as degrees
    std::string hint;
    if (s.dimension == dim::angle && n && n.IsScalar() &&
        n.Scalar().find_first_not_of("0123456789.eE+- \t") == std::string::npos)
      hint = fmt::format("; a number without a unit is in radians: for degrees write '{} deg'", n.Scalar());
    fail(k, fmt::format("value {} is not allowed: it must be {} {:g}{} ({}){}", shown, rel, b,
                        with_unit ? " " + s.dimension.str() : std::string(), s.help, hint));
  };
  if (s.min && (s.min_exclusive ? !(v > *s.min) : !(v >= *s.min))) bad(s.min_exclusive ? ">" : ">=", *s.min);
  if (s.max && (s.max_exclusive ? !(v < *s.max) : !(v <= *s.max))) bad(s.max_exclusive ? "<" : "<=", *s.max);
  return v;
}

std::optional<double> MapReader::opt_quantity(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsScalar())
    fail(k, fmt::format("expected a quantity with unit {} (e.g. {}), got a {}", s.dimension.str(),
                        example_of(s.dimension), n.IsMap() ? "map" : "list"));
  std::string why;
  auto qv = parse_quantity(n.Scalar(), &why);
  if (!qv) fail(k, why);
  // A bare number is taken as SI; a unit must match the key's dimension.
  std::string text = n.Scalar();
  bool has_unit = qv->dimension != dim::none;
  if (has_unit && qv->dimension != s.dimension)
    fail(k, fmt::format("'{}' has unit {} but {} needs {} (e.g. {})", text, qv->dimension.str(), k, s.dimension.str(),
                        example_of(s.dimension)));
  double v = check_range(k, s, qv->value, n);
  out_[k] = fmt_si(v);
  return v;
}

std::vector<double> MapReader::quantity_list(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return {};
  if (n.IsScalar()) return {*opt_quantity(k)};
  if (!n.IsSequence() || n.size() == 0)
    fail(k, fmt::format("expected a quantity with unit {} or a list of them (e.g. [{}, ...]), got {}",
                        s.dimension.str(), example_of(s.dimension), n.IsMap() ? "a map" : "an empty list"));
  std::vector<double> v;
  YAML::Node o;
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node e = n[i];
    auto bad = [&](const std::string& msg) {
      SourceLocation w = l_.loc(e, key_path(k));
      if (w.line == 0 && w.origin.empty()) w = where(k);
      throw InputError(w, key_path(k), fmt::format("element {}: {}", i + 1, msg));
    };
    if (!e.IsScalar())
      bad(fmt::format("expected a quantity with unit {} (e.g. {})", s.dimension.str(), example_of(s.dimension)));
    std::string why;
    auto qv = parse_quantity(e.Scalar(), &why);
    if (!qv) bad(why);
    if (qv->dimension != dim::none && qv->dimension != s.dimension)
      bad(fmt::format("'{}' has unit {} but {} needs {} (e.g. {})", e.Scalar(), qv->dimension.str(), k,
                      s.dimension.str(), example_of(s.dimension)));
    v.push_back(check_range(k, s, qv->value, e));
    o.push_back(fmt_si(v.back()));
  }
  o.SetStyle(YAML::EmitterStyle::Flow);
  out_[k] = o;
  return v;
}

std::optional<double> MapReader::opt_number(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsScalar()) fail(k, "expected a number");
  std::string why;
  auto qv = parse_quantity(n.Scalar(), &why);
  if (!qv) fail(k, why);
  if (qv->dimension != dim::none)
    fail(k, fmt::format("expected a plain number, got '{}' with unit {}", n.Scalar(), qv->dimension.str()));
  double v = check_range(k, s, qv->value, n);
  out_[k] = fmt_si(v);
  return v;
}

long MapReader::integer(const std::string& k) {
  auto v = number(k);
  if (std::floor(v) != v) fail(k, fmt::format("expected a whole number, got {:g}", v));
  out_[k] = fmt::format("{}", static_cast<long>(v));
  return static_cast<long>(v);
}

bool MapReader::boolean(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return false;
  bool b = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) fail(k, "expected true or false");
  out_[k] = b;
  return b;
}

std::optional<std::string> MapReader::opt_string(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsScalar()) fail(k, "expected a string");
  out_[k] = n.Scalar();
  return n.Scalar();
}

std::string MapReader::enumeration(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) fail(k, "required key is missing");
  if (!n.IsScalar()) fail(k, "expected one of the listed words");
  const std::string v = n.Scalar();
  if (std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end())
    fail(k, fmt::format("'{}' is not a valid choice{}", v, did_you_mean(v, s.choices)));
  out_[k] = v;
  return v;
}

std::optional<Vec3> MapReader::opt_vec3(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsSequence() || n.size() != 3) fail(k, "expected a list of three values, e.g. [0, 0, -70 m/s]");
  Vec3 v;
  YAML::Node o;
  for (int i = 0; i < 3; ++i) {
    if (!n[i].IsScalar()) fail(k, "expected a list of three values");
    std::string why;
    auto qv = parse_quantity(n[i].Scalar(), &why);
    if (!qv) fail(k, why);
    if (qv->dimension != dim::none && qv->dimension != s.dimension)
      fail(k, fmt::format("component '{}' has unit {} but needs {}", n[i].Scalar(), qv->dimension.str(),
                          s.dimension.str()));
    v[i] = qv->value;
    o.push_back(fmt_si(v[i]));
  }
  o.SetStyle(YAML::EmitterStyle::Flow);
  out_[k] = o;
  return v;
}

std::vector<std::string> MapReader::string_list(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  std::vector<std::string> v;
  if (!n || n.IsNull()) return v;
  // "x, y" or "x y" is taken as [x, y]. (A new node, not an assignment to n, which would
  // overwrite the input node and lose its position.)
  auto split_words = [](const std::string& text) {
    YAML::Node split(YAML::NodeType::Sequence);
    std::string word;
    for (char c : text + ",") {
      if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
        if (!word.empty()) split.push_back(word);
        word.clear();
      } else {
        word += c;
      }
    }
    return split;
  };
  const YAML::Node seq = n.IsScalar() ? split_words(n.Scalar()) : n;
  if (!seq.IsSequence()) fail(k, "expected a list of strings");
  YAML::Node o;
  for (const auto& e : seq) {
    if (!e.IsScalar()) fail(k, "expected a list of strings");
    v.push_back(e.Scalar());
    o.push_back(e.Scalar());
  }
  o.SetStyle(YAML::EmitterStyle::Flow);
  out_[k] = o;
  return v;
}

std::optional<YAML::Node> MapReader::raw(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (!n || n.IsNull()) return std::nullopt;
  return n;
}

MapReader MapReader::map(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  if (n && !n.IsNull() && !n.IsMap()) fail(k, fmt::format("expected a map of keys ({})", s.help));
  const YAML::Node m = (!n || n.IsNull()) ? YAML::Node(YAML::NodeType::Map) : n;  // keep n's position
  YAML::Node o(YAML::NodeType::Map);
  out_[k] = o;
  return MapReader(l_, m, key_path(k), key_pattern(k), out_[k], node_[k] ? key_where(k) : where());
}

std::vector<MapReader> MapReader::list(const std::string& k) {
  const auto& s = spec(k);
  auto n = value_node(k, s);
  std::vector<MapReader> v;
  if (!n || n.IsNull()) return v;
  if (!n.IsSequence()) fail(k, fmt::format("expected a list ({})", s.help));
  YAML::Node o(YAML::NodeType::Sequence);
  for (size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap())
      throw InputError(l_.loc(n[i], key_path(k)), fmt::format("{}[{}]", key_path(k), i), "expected a map");
    o.push_back(YAML::Node(YAML::NodeType::Map));
  }
  out_[k] = o;
  for (size_t i = 0; i < n.size(); ++i)
    v.emplace_back(l_, n[i], fmt::format("{}[{}]", key_path(k), i), key_pattern(k) + "[]", out_[k][i]);
  return v;
}

std::vector<std::pair<std::string, MapReader>> MapReader::named_maps() {
  std::vector<std::pair<std::string, MapReader>> v;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    std::string name = it->first.Scalar();
    used_.insert(name);
    if (!it->second.IsMap())
      throw InputError(l_.loc(it->second, key_path(name)), key_path(name), "expected a map of properties");
    out_[name] = YAML::Node(YAML::NodeType::Map);
    v.emplace_back(name, MapReader(l_, it->second, key_path(name), pattern_ + ".*", out_[name],
                                   l_.loc(it->first, key_path(name))));
  }
  return v;
}

void MapReader::finish() {
  const auto allowed = allowed_keys();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    std::string k = it->first.Scalar();
    if (used_.count(k)) continue;
    bool known = std::find(allowed.begin(), allowed.end(), k) != allowed.end();
    throw InputError(l_.loc(it->first, key_path(k)), key_path(k),
                     known ? "this key does not apply here (see docs/scenario-reference.md)"
                           : "unknown key" + did_you_mean(k, allowed));
  }
}

RegionSpec read_region(MapReader r, const Scenario& sc) {
  RegionSpec g;
  g.where = r.where();
  auto t = r.enumeration("type");
  using T = RegionSpec::Type;
  if (t == "all")
    g.type = T::All;
  else if (t == "box") {
    g.type = T::Box;
    g.min = r.vec3("min");
    g.max = r.vec3("max");
    for (int d = 0; d < 3; ++d)
      if (!(g.max[d] > g.min[d])) r.fail("max", "box region must have max > min in every component");
  } else if (t == "sphere") {
    g.type = T::Sphere;
    g.center = r.vec3("center");
    g.radius = r.quantity("radius");
  } else if (t == "half_space") {
    g.type = T::HalfSpace;
    g.point = r.vec3("point");
    g.normal = r.direction("normal");
  } else if (t == "layer") {
    g.type = T::Layer;
    g.layer = r.opt_string("layer").value_or("");
    if (g.layer.empty()) r.fail("layer", "required key is missing");
    std::vector<std::string> names;
    bool found = false;
    for (size_t l = 0; l < sc.target.layers.size(); ++l) {
      names.push_back(sc.target.layers[l].name);
      if (sc.target.layers[l].name == g.layer || std::to_string(l) == g.layer) found = true;
    }
    if (!found)
      r.fail("layer",
             fmt::format("no layer named '{}'{}", g.layer,
                         names.empty() ? std::string(" (the target has no layers)") : did_you_mean(g.layer, names)));
  } else if (t == "material") {
    g.type = T::Material;
    g.material = r.opt_string("material").value_or("");
    if (g.material.empty()) r.fail("material", "required key is missing");
    if (sc.material_index(g.material) < 0) {
      std::vector<std::string> names;
      for (auto& m : sc.materials) names.push_back(m.name);
      r.fail("material", fmt::format("unknown material '{}'{}", g.material, did_you_mean(g.material, names)));
    }
  } else if (t == "surface") {
    g.type = T::Surface;
    g.depth = r.quantity("depth");
  }
  r.finish();
  return g;
}

int axis_of(const std::string& a) { return a == "x" ? 0 : (a == "y" ? 1 : 2); }

// Pre-checks of the lattice that build_body fills, so that these errors name a line of the file:
// a spacing far too small, a shape thinner than half a spacing or without any lattice point,
// removal regions that leave nothing, periodic directions shorter than two horizons. Mirrors
// fill_lattice (geometry/shapes.cpp) and the removal and periodic checks of build_body
// (pd/build.cpp), which stay as a backstop. Only scans until the first particle that is kept.
void check_lattice(const MapReader& t, const MapReader& s, const Scenario& sc) {
  const TargetSpec& tg = sc.target;
  const ShapeSpec& sh = tg.shape;
  const double dx = tg.spacing;
  const LatticeBox box = lattice_box(sh, dx, tg.lattice_origin);
  const Vec3 lo = box.lo, hi = box.hi, origin = box.origin;
  std::array<long, 3> dims{1, 1, 1};
  for (int d = 0; d < 3; ++d) {
    const double ext = hi[d] - lo[d];
    if (ext < 0.5 * dx)
      s.fail("", fmt::format("the shape is {:g} m across along {}, less than half the spacing ({:g} m), so no "
                             "lattice of that spacing fits in it (check the units)",
                             ext, "xyz"[d], dx));
    const double n = box.cells[d];
    if (tg.periodic[d] && tg.lattice_origin)
      t.fail("lattice_origin",
             "periodic directions need the default lattice (cells centred in the box): leave out lattice_origin");
    if (tg.periodic[d] && std::abs(ext / dx - n) > 1e-6)
      t.fail("periodic", fmt::format("the body is {:g} m long along {}, not a whole number of spacings ({:g}): the "
                                     "period would silently become {:g} m",
                                     ext, "xyz"[d], ext / dx, n * dx));
    if (n > 1e5)
      t.fail("spacing",
             fmt::format("{:g} lattice cells along {}: the spacing is too small for the shape", n, "xyz"[d]));
    dims[d] = static_cast<long>(n);
  }
  if (double(dims[0]) * double(dims[1]) * double(dims[2]) > 2e9)
    t.fail("spacing", fmt::format("{} x {} x {} lattice cells in the bounding box, more than the supported 2e9: the "
                                  "spacing is too small for the shape",
                                  dims[0], dims[1], dims[2]));
  const long reach = static_cast<long>(std::floor(tg.horizon / dx + 1e-9));
  for (int d = 0; d < 3; ++d)
    if (tg.periodic[d] && dims[d] <= 2 * reach)
      t.fail("periodic", fmt::format("periodic direction {} has {}; more than twice the horizon ({} cells) "
                                     "is needed, so make the body longer along {} or the horizon shorter",
                                     "xyz"[d], counted(dims[d], "lattice cell"), 2 * reach, "xyz"[d]));
  long inside = 0;
  for (long k = 0; k < dims[2]; ++k)
    for (long j = 0; j < dims[1]; ++j)
      for (long i = 0; i < dims[0]; ++i) {
        const Vec3 x = origin + dx * Vec3{double(i), double(j), double(k)};
        if (!inside_shape(sh, x, tg.lattice_origin ? kBoundaryTolerance * dx : 0.0)) continue;
        ++inside;
        if (tg.remove.empty()) return;
        if (!removed_by_target(sc, x, surface_depth(sh, x))) return;
      }
  if (inside == 0) s.fail("", "the shape contains no lattice points: it is empty or thinner than the spacing");
  t.fail("remove", fmt::format("the removal regions remove every particle of the body ({})",
                               inside == 1 ? "its only lattice point" : fmt::format("all {} lattice points", inside)));
}

void read_target(MapReader t, Scenario& sc) {
  auto& tg = sc.target;
  tg.spacing = t.quantity("spacing");
  tg.lattice_origin = t.opt_vec3("lattice_origin");
  {
    auto n = t.raw("horizon");
    if (!n->IsScalar())
      t.fail("horizon", fmt::format("expected a length ('1.5 mm') or a multiple of the spacing ('3.0001 dx'), got a {}",
                                    n->IsMap() ? "map" : "list"));
    std::string text = n->Scalar();
    std::string why;
    auto pos = text.find("dx");
    if (pos != std::string::npos) {
      auto qv = parse_quantity(text.substr(0, pos), &why);
      if (!qv || qv->dimension != dim::none || text.substr(pos) != "dx")
        t.fail("horizon", fmt::format("'{}' is not 'N dx'", text));
      tg.horizon = qv->value * tg.spacing;
    } else {
      auto qv = parse_quantity(text, &why);
      if (!qv) t.fail("horizon", why);
      if (qv->dimension != dim::length && qv->dimension != dim::none)
        t.fail("horizon", fmt::format("'{}' is not a length or 'N dx'", text));
      tg.horizon = qv->value;
    }
    if (!(tg.horizon >= tg.spacing))
      t.fail("horizon", fmt::format("horizon {:g} m is smaller than the spacing {:g} m: particles would have no bonds",
                                    tg.horizon, tg.spacing));
    if (tg.horizon > 12 * tg.spacing)
      t.fail("horizon", fmt::format("horizon {:g} spacings is above the supported 12", tg.horizon / tg.spacing));
    t.set_out("horizon", fmt_si(tg.horizon));
  }

  auto s = t.map("shape");
  auto& sh = tg.shape;
  auto type = s.enumeration("type");
  using ST = ShapeSpec::Type;
  if (type == "box" || type == "half_space_block") {
    sh.type = type == "box" ? ST::Box : ST::HalfSpaceBlock;
    sh.min = s.vec3("min");
    sh.max = s.vec3("max");
    for (int d = 0; d < 3; ++d)
      if (!(sh.max[d] > sh.min[d])) s.fail("max", "max must exceed min in every component");
    if (sh.type == ST::HalfSpaceBlock) {
      sh.normal = s.direction("normal");
    }
  } else if (type == "cylinder") {
    sh.type = ST::Cylinder;
    sh.center = s.vec3("center");
    sh.radius = s.quantity("radius");
    sh.height = s.quantity("height");
    sh.axis = axis_of(s.enumeration("axis"));
  } else if (type == "sphere") {
    sh.type = ST::Sphere;
    sh.center = s.vec3("center");
    sh.radius = s.quantity("radius");
  } else {
    sh.type = ST::LeadingEdge;
    sh.apex_radius = s.quantity("apex_radius");
    sh.apex_height = s.quantity("apex_height");
    sh.half_width = s.quantity("half_width");
    sh.y_min = s.quantity("y_min");
    sh.length = s.quantity("length");
    if (!(sh.y_min < sh.apex_height)) s.fail("y_min", "y_min must be below apex_height");
    sh.thickness = s.opt_quantity("thickness").value_or(0.0);
  }
  s.finish();

  auto check_material = [&](MapReader& r, const std::string& k, const std::string& name) {
    if (sc.material_index(name) < 0) {
      std::vector<std::string> names;
      for (auto& m : sc.materials) names.push_back(m.name);
      r.fail(k, fmt::format("unknown material '{}'{}", name, did_you_mean(name, names)));
    }
  };
  if (t.has("material")) {
    tg.material = *t.opt_string("material");
    check_material(t, "material", tg.material);
  }
  auto layers = t.list("layers");
  if (t.has("material") && !layers.empty()) t.fail("layers", "give either 'material' or 'layers', not both");
  if (!t.has("material") && layers.empty()) t.fail("material", "required key is missing (or give 'layers')");
  double total = 0;
  for (auto& l : layers) {
    LayerSpec ls;
    ls.material = *l.opt_string("material");
    check_material(l, "material", ls.material);
    ls.thickness = l.quantity("thickness");
    ls.where = l.where("thickness");
    ls.key = l.path_of("thickness");
    ls.name = l.opt_string("name").value_or(ls.material);
    l.set_out("name", ls.name);
    total += ls.thickness;
    tg.layers.push_back(ls);
    l.finish();
  }
  if (!layers.empty()) {
    double body = 0;
    std::string what;
    switch (sh.type) {
      case ST::LeadingEdge:
        if (sh.thickness == 0) sh.thickness = total;
        s.set_out("thickness", fmt_si(sh.thickness));
        body = sh.thickness;
        what = "the shell thickness";
        break;
      case ST::Sphere:
        body = sh.radius;
        what = "the sphere radius";
        break;
      case ST::Cylinder:
        body = sh.radius;
        what = "the cylinder radius";
        break;
      default: {
        // Layers are measured inward from the face whose outward normal is `normal` (+z for a box).
        Vec3 ext = sh.max - sh.min;
        body = std::abs(dot(ext, sh.normal));
        what = "the body's extent along its normal";
      }
    }
    if (total > body * (1 + 1e-12))
      t.fail("layers", fmt::format("the layers are {:g} m thick in all, more than {} ({:g} m)", total, what, body));
  } else if (sh.type == ST::LeadingEdge) {
    if (sh.thickness == 0) s.fail("thickness", "required for a leading edge without layers");
  }

  for (const auto& p : t.string_list("periodic")) {
    if (p != "x" && p != "y" && p != "z") t.fail("periodic", fmt::format("'{}' is not one of x, y, z", p));
    if (sh.type != ST::Box) t.fail("periodic", "periodic directions need a box shape");
    tg.periodic[axis_of(p)] = true;
  }
  for (auto& r : t.list("remove")) tg.remove.push_back(read_region(r, sc));
  check_lattice(t, s, sc);
  for (auto& c : t.list("precracks")) {
    PrecrackSpec p;
    p.axis = axis_of(c.enumeration("normal"));
    p.at = c.quantity("at");
    p.min = c.vec3("min");
    p.max = c.vec3("max");
    for (int d = 0; d < 3; ++d)
      if (d != p.axis && !(p.max[d] > p.min[d]))
        c.fail("max", "the crack rectangle needs max > min in its two in-plane components");
    c.finish();
    tg.precracks.push_back(p);
  }
  for (auto& b : t.list("boundary")) {
    BoundarySpec bs;
    auto bt = b.enumeration("type");
    bs.type = bt == "clamped"    ? BoundarySpec::Type::Clamped
              : bt == "velocity" ? BoundarySpec::Type::Velocity
                                 : BoundarySpec::Type::Absorbing;
    if (bs.type != BoundarySpec::Type::Absorbing || b.has("region"))  // a sponge: the whole face by default
      bs.region = read_region(b.map("region"), sc);
    if (bs.type == BoundarySpec::Type::Velocity) bs.velocity = b.vec3("velocity");
    if (bs.type == BoundarySpec::Type::Absorbing) {
      bs.point = b.vec3("point");
      bs.normal = b.direction("normal");
      bs.thickness = b.quantity("thickness");
      bs.damping = b.number("damping");
    } else {
      for (const char* k : {"point", "normal", "thickness"})
        if (b.has(k)) b.fail(k, "only an absorbing boundary has a face (point, normal, thickness)");
    }
    {
      auto comps = b.string_list("components");
      if (comps.empty()) b.fail("components", "name at least one of x, y, z");
      bs.components = {false, false, false};
      for (const auto& c : comps) {
        if (c != "x" && c != "y" && c != "z") b.fail("components", fmt::format("'{}' is not one of x, y, z", c));
        bs.components[axis_of(c)] = true;
      }
    }
    b.finish();
    tg.boundary.push_back(bs);
  }
  for (auto& v : t.list("initial_velocity")) {
    InitialVelocitySpec iv;
    auto vt = v.enumeration("type");
    iv.region = read_region(v.map("region"), sc);
    if (vt == "uniform") {
      iv.velocity = v.vec3("velocity");
    } else {
      iv.type = InitialVelocitySpec::Type::Pulse;
      iv.center = v.vec3("center");
      iv.direction = v.direction("direction");
      iv.width = v.quantity("width");
      iv.amplitude = v.quantity("amplitude");
    }
    v.finish();
    tg.initial_velocity.push_back(iv);
  }
  t.finish();
}

std::string vec_text(Vec3 v) { return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v.x, v.y, v.z); }

// impactors[].aim with aim.point, on any target: the face the point lies on gives the outward
// normal (aim.normal picks one where the point is on an edge, and must agree with it), aim.direction
// (projected onto the surface) the tangential velocity's direction; the start then as on the
// leading edge, and Simulation::add_spheres moves the line of flight onto the particles' envelope.
AimedStart aim_at_point(MapReader& a, const TargetSpec& t, double rs) {
  for (const char* k : {"offset", "line"})
    if (a.has(k)) a.fail(k, fmt::format("aim.{} places the aim on a leading edge without aim.point; leave it out", k));
  SurfaceAim aim;
  aim.speed = a.quantity("speed");
  aim.angle = a.quantity("angle");
  aim.gap = a.quantity("gap");
  aim.launch_time = a.quantity("launch_time");
  const Vec3 p = a.vec3("point");
  // 1% of a spacing: nearer than that the lattice cannot tell the point from the face
  const double tol = 0.01 * t.spacing;
  const auto faces = surface_faces_at(t.shape, p, tol);
  std::string names;
  for (const auto& f : faces) names += (names.empty() ? "" : " and ") + f.name;
  if (faces.empty())
    a.fail("point", fmt::format("{} m is not on the target's surface (nearer than {:g} m, 1% of the spacing, to a "
                                "face of the shape)",
                                vec_text(p), tol));
  const double max_misalignment = 1.0 * std::numbers::pi / 180;  // 1 deg
  const SurfaceFace* face = nullptr;
  if (a.has("normal")) {
    const Vec3 n = a.direction("normal");
    double nearest = 1e300;
    for (const auto& f : faces) {
      const double angle = std::acos(std::clamp(dot(n, f.normal), -1.0, 1.0));
      if (angle < nearest) {
        nearest = angle;
        face = &f;
      }
    }
    if (nearest > max_misalignment)
      a.fail("normal", fmt::format("the point lies on {}, of outward normal {}; {} is {:.3g} deg from it (at most 1)",
                                   faces.size() > 1 ? names + " (the nearest: " + face->name + ")" : names,
                                   vec_text(face->normal), vec_text(n), nearest * 180 / std::numbers::pi));
  } else {
    if (faces.size() > 1)
      a.fail("point",
             fmt::format("{} m lies on an edge, on {}: give aim.normal, the outward normal of the face to aim at",
                         vec_text(p), names));
    face = &faces[0];
  }
  aim.point = face->point;
  aim.normal = face->normal;
  if (a.has("direction")) {
    const Vec3 given = a.vec3("direction");
    if (norm(given) == 0) a.fail("direction", "direction must not be zero");
    const Vec3 dir = normalized(given);
    const Vec3 along = dir - dot(dir, aim.normal) * aim.normal;  // its part along the surface
    if (norm(along) < std::sin(max_misalignment))
      a.fail("direction", fmt::format("{} is along the surface's normal {}: it gives the direction of the tangential "
                                      "velocity, along the surface",
                                      vec_text(given), vec_text(aim.normal)));
    aim.direction = normalized(along);
  } else {
    aim.direction = default_aim_direction(aim.normal);
  }
  a.set_out("normal", aim.normal);
  a.set_out("direction", aim.direction);
  a.finish();
  return aim_start(aim, rs);
}

// (the value was checked against the same table's names by the schema)
template <class E, size_t N>
E pick(const std::string& v, const Choice<E> (&choices)[N]) {
  for (const auto& c : choices)
    if (v == c.name) return c.value;
  throw std::logic_error("enum value not mapped: " + v);
}

void read_pd(MapReader p, PdOptions& o) {
  o.micromodulus = pick(p.enumeration("micromodulus"), kMicromodulusChoices);
  o.partial_volume = pick(p.enumeration("partial_volume"), kPartialVolumeChoices);
  o.surface_correction = pick(p.enumeration("surface_correction"), kSurfaceCorrectionChoices);
  o.calibration = pick(p.enumeration("calibration"), kCalibrationChoices);
  o.mass = pick(p.enumeration("mass"), kMassChoices);
  o.compression = pick(p.enumeration("compression"), kCompressionChoices);
  o.interface_stiffness = pick(p.enumeration("interface_stiffness"), kInterfaceStiffnessChoices);
  o.interface_strength = pick(p.enumeration("interface_strength"), kInterfaceStrengthChoices);
  o.failure = pick(p.enumeration("failure"), kFailureChoices);
  if (o.failure == Failure::Lammps && o.compression != Compression::Elastic)
    p.fail("failure", "the LAMMPS rule comes with LAMMPS's elastic bonds: set pd.compression: elastic");
  o.contact_rule = pick(p.enumeration("contact_rule"), kContactRuleChoices);
  o.contact_distance = p.number("contact_distance");
  o.contact_stiffness = p.number("contact_stiffness");
  if (o.calibration == Calibration::Lattice && o.surface_correction == SurfaceCorrection::Energy)
    p.fail("calibration", "lattice calibration and the energy surface correction both rescale the bulk; choose one");
  p.finish();
}

void read_output(MapReader o, OutputSpec& out) {
  out.interval = o.integer("interval");
  out.timeseries_interval = o.integer("timeseries_interval");
  out.snapshots = o.boolean("snapshots");
  out.fields = o.string_list("fields");
  for (const auto& f : out.fields)
    if (!find_field(f))
      o.fail("fields", fmt::format("'{}' is not a snapshot field{}", f, did_you_mean(f, field_names())));
  out.colormap = o.enumeration("colormap");
  std::set<std::string> names;
  for (auto& im : o.list("images")) {
    ImageSpec is;
    is.field = im.enumeration("field");
    is.title = im.opt_string("title").value_or("");
    is.section_point = im.opt_vec3("section_point");
    is.section_normal = im.opt_vec3("section_normal");
    if (is.section_point.has_value() != is.section_normal.has_value())
      im.fail(is.section_point ? "section_normal" : "section_point",
              "a section needs both section_point and section_normal");
    if (is.section_normal && norm(*is.section_normal) == 0) im.fail("section_normal", "normal must not be zero");
    // A section is seen along its normal unless a view is given; that view must see the cut face.
    if (im.has("view")) {
      is.view = im.enumeration("view");
      if (is.section_normal) {
        const Vec3 n = normalized(*is.section_normal);
        auto sees = [&](const std::string& v) {
          Vec3 cam, up;
          view_basis(v, cam, up);
          return dot(cam, n);
        };
        if (const double c = sees(is.view); c < 0.2) {
          std::string fine;
          for (const auto& v : find_key("output.images[].view")->choices)
            if (sees(v) >= 0.2) fine += (fine.empty() ? "" : ", ") + v;
          im.fail("view", fmt::format("view '{}' {} the cut face of the section (normal [{:g}, {:g}, {:g}]): give a "
                                      "view that sees it ({}) or leave view out to look along the normal",
                                      is.view, c < -0.2 ? "looks at the uncut side, not at" : "looks edge-on at", n.x,
                                      n.y, n.z, fine));
        }
      }
    } else {
      is.view = is.section_normal ? "" : "iso";
      if (!is.section_normal) im.set_out("view", "iso");
    }
    is.colormap = im.has("colormap") ? im.enumeration("colormap") : out.colormap;
    is.width = static_cast<int>(im.integer("width"));
    is.height = static_cast<int>(im.integer("height"));
    is.min = im.opt_number("min");
    is.max = im.opt_number("max");
    if (is.min && is.max && !(*is.max > *is.min)) im.fail("max", "max must exceed min");
    is.deformed = im.boolean("deformed");
    is.hide_removed = im.boolean("hide_removed");
    is.zoom_center = im.opt_vec3("zoom_center");
    is.zoom_size = im.opt_quantity("zoom_size");
    if (is.zoom_center.has_value() != is.zoom_size.has_value())
      im.fail(is.zoom_center ? "zoom_size" : "zoom_center", "a zoom needs both zoom_center and zoom_size");
    is.show_impactors = im.boolean("show_impactors");
    is.at = im.quantity_list("at");
    for (size_t k = 1; k < is.at.size(); ++k)
      if (!(is.at[k] > is.at[k - 1]))
        im.fail("at", fmt::format("the times must increase: element {} ({:g} s) is not after element {} ({:g} s)",
                                  k + 1, is.at[k], k, is.at[k - 1]));
    if (is.at.size() > 16) im.fail("at", fmt::format("{} times: a montage takes at most 16 panels", is.at.size()));
    is.name = im.opt_string("name").value_or(
        is.field + "_" + (is.view.empty() ? "section" : is.view + (is.section_point ? "_section" : "")));
    for (char c : is.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
        im.fail("name", "use letters, digits, '_' and '-' only");
    if (!names.insert(is.name).second)
      im.fail(im.has("name") ? "name" : "field",
              fmt::format("a second picture named '{}' would overwrite the first: give each a distinct name", is.name));
    im.finish();
    out.images.push_back(is);
  }
  o.finish();
}

std::string base_name(const std::string& path) {
  auto s = path.substr(path.find_last_of('/') + 1);
  auto dot = s.find_last_of('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

constexpr const char* kSetForms = "--set key.path=value, a list element as key[i].sub or key.i.sub";

// A --set key path into its parts: "impactors[0].diameter" and "impactors.0.diameter" both give
// impactors, 0, diameter. An index in brackets must be a whole number right after a key and be
// followed by '.', '[' or the end (empty parts are left to apply_override, which names them).
std::vector<std::string> split_key_path(const std::string& path) {
  auto refuse = [&](const std::string& why) {
    SourceLocation s;
    s.origin = "--set " + path;
    throw InputError(s, path, fmt::format("{} (expected {})", why, kSetForms));
  };
  std::vector<std::string> parts{""};
  bool closed = false;  // just after "[i]": the last part is complete
  for (size_t i = 0; i < path.size(); ++i) {
    const char ch = path[i];
    if (ch == '.') {
      parts.emplace_back();
      closed = false;
    } else if (ch == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos) refuse("an unclosed '['");
      const std::string idx = path.substr(i + 1, close - i - 1);
      if (parts.back().empty() && !closed) refuse("'[' without a key before it");
      if (idx.empty() || !std::all_of(idx.begin(), idx.end(), ::isdigit))
        refuse(fmt::format("the list index '{}' is not a whole number", idx));
      if (close + 1 < path.size() && path[close + 1] != '.' && path[close + 1] != '[')
        refuse(fmt::format("'{}' after ']'", path[close + 1]));
      parts.push_back(idx);
      i = close;
      closed = true;
      if (i + 1 < path.size() && path[i + 1] == '.') {  // "[0].x": the '.' only separates
        ++i;
        parts.emplace_back();
        closed = false;
      }
    } else if (ch == ']') {
      refuse("a ']' without its '['");
    } else {
      parts.back() += ch;
    }
  }
  return parts;
}

void apply_override(YAML::Node root, const Override& o, Loader& l) {
  const std::vector<std::string> parts = split_key_path(o.path);
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    SourceLocation s;
    s.file = l.file;
    s.origin = "--set " + o.path;
    throw InputError(s, o.path, fmt::format("cannot read value '{}': {}", o.value, e.msg));
  }
  std::vector<YAML::Node> chain{root};
  std::string concrete;
  for (size_t i = 0; i < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    const auto& p = parts[i];
    bool last = i + 1 == parts.size();
    bool is_index = !p.empty() && std::all_of(p.begin(), p.end(), ::isdigit);
    if (p.empty()) {
      SourceLocation s;
      s.file = l.file;
      s.origin = "--set " + o.path;
      throw InputError(s, o.path, "the key path has an empty part (use --set a.b.c=value)");
    }
    if (!cur.IsMap() && !cur.IsSequence()) {  // e.g. --set time.end.x=1: descend into a map instead
      SourceLocation s;
      s.file = l.file;
      s.origin = "--set " + o.path;
      throw InputError(s, o.path, fmt::format("'{}' holds a single value, so it has no key '{}'", concrete, p));
    }
    if (is_index && cur.IsSequence()) {
      const size_t idx = p.size() > 9 ? std::numeric_limits<size_t>::max() : std::stoul(p);
      if (idx >= cur.size()) {
        SourceLocation s;
        s.file = l.file;
        s.origin = "--set " + o.path;
        const std::string has = cur.size() == 0 ? "is an empty list" : "has only " + counted(cur.size(), "element");
        throw InputError(s, o.path, fmt::format("index {} is past the end: '{}' {}", p, concrete, has));
      }
      concrete += fmt::format("[{}]", idx);
      if (last)
        cur[idx] = value;
      else
        chain.push_back(cur[idx]);
    } else {
      concrete += (concrete.empty() ? "" : ".") + p;
      if (last)
        cur[p] = value;
      else {
        if (!cur[p] || !(cur[p].IsMap() || cur[p].IsSequence())) cur[p] = YAML::Node(YAML::NodeType::Map);
        chain.push_back(cur[p]);
      }
    }
  }
  l.overridden[concrete] = o.path;
}

// --- include: files merged under the scenario ------------------------------------------------

// Duplicate keys are reported per file, before merging could hide one of them.
void check_unique_keys(const YAML::Node& n, const Loader& l, const std::string& path) {
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) check_unique_keys(n[i], l, fmt::format("{}[{}]", path, i));
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, int> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) continue;  // check_keys reports non-scalar keys
    const std::string k = it->first.Scalar(), kp = path.empty() ? k : path + "." + k;
    if (auto [prev, fresh] = seen.emplace(k, it->first.Mark().line + 1); !fresh)
      throw InputError(l.loc(it->first, kp), kp,
                       fmt::format("given twice (first at line {}); YAML would silently keep only one", prev->second));
    check_unique_keys(it->second, l, kp);
  }
}

// base's keys first, in its order, then top's own; where both have a key, top's value wins, and two
// maps are merged key by key. Lists and single values are replaced whole. The nodes are shared, not
// copied, so every value keeps the line of the file it came from.
YAML::Node merge_under(const YAML::Node& base, const YAML::Node& top) {
  YAML::Node out(YAML::NodeType::Map);
  std::set<std::string> taken;
  for (auto b = base.begin(); b != base.end(); ++b) {
    const std::string k = b->first.Scalar();
    auto t = std::find_if(top.begin(), top.end(), [&](const auto& kv) { return kv.first.Scalar() == k; });
    if (t == top.end()) {
      out.force_insert(b->first, b->second);
      continue;
    }
    taken.insert(k);
    out.force_insert(t->first, b->second.IsMap() && t->second.IsMap() ? merge_under(b->second, t->second) : t->second);
  }
  for (auto t = top.begin(); t != top.end(); ++t)
    if (!taken.count(t->first.Scalar())) out.force_insert(t->first, t->second);
  return out;
}

YAML::Node read_yaml_file(const std::string& path, const SourceLocation& from) {
  std::error_code ec;
  std::ifstream in(path);
  if (std::filesystem::is_directory(path, ec) || !in)
    throw InputError(from, "include", fmt::format("cannot open the included file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::ParserException& e) {
    throw InputError(SourceLocation{path, e.mark.line + 1, e.mark.column + 1, ""}, "",
                     fmt::format("YAML syntax: {}", e.msg));
  }
}

// Replaces root's `include` by the files it names, merged under root (root's own keys win; of two
// included files the later wins). Paths are relative to the including file; includes may nest.
YAML::Node expand_includes(YAML::Node root, const std::string& file, Loader& l, std::vector<std::string>& chain,
                           std::vector<std::string>& files) {
  check_unique_keys(root, l, "");
  const YAML::Node inc = root["include"];
  if (!inc) return root;
  const SourceLocation where = l.loc(inc, "include");
  std::vector<std::string> names;
  if (inc.IsScalar())
    names.push_back(inc.Scalar());
  else if (inc.IsSequence())
    for (const auto& n : inc) {
      if (!n.IsScalar()) throw InputError(where, "include", "expected a file name or a list of file names");
      names.push_back(n.Scalar());
    }
  else
    throw InputError(where, "include", "expected a file name or a list of file names");
  root.remove("include");
  YAML::Node base(YAML::NodeType::Map);
  for (const auto& name : names) {
    namespace fs = std::filesystem;
    const fs::path p = fs::path(name).is_absolute() ? fs::path(name) : fs::path(file).parent_path() / name;
    const std::string path = p.lexically_normal().string();
    if (std::find(chain.begin(), chain.end(), path) != chain.end())
      throw InputError(where, "include",
                       fmt::format("'{}' includes itself (through {})", path, fmt::join(chain, " -> ")));
    if (chain.size() >= 8) throw InputError(where, "include", "includes nest more than 8 deep");
    YAML::Node child = read_yaml_file(path, where);
    if (!child.IsMap()) throw InputError(SourceLocation{path}, "", "an included file must be a map of keys");
    l.included.emplace_back(child, path);
    chain.push_back(path);
    child = expand_includes(child, path, l, chain, files);
    chain.pop_back();
    files.push_back(path);
    base = merge_under(base, child);
  }
  return merge_under(base, root);
}

}  // namespace

Override parse_override(const std::string& arg) {
  auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    SourceLocation s;
    s.origin = "--set";
    throw InputError(s, arg, fmt::format("expected {}", kSetForms));
  }
  auto trim = [](std::string v) {
    const auto b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
  };
  Override o{trim(arg.substr(0, eq)), arg.substr(eq + 1)};
  split_key_path(o.path);  // (a malformed path is refused here, before any file is read)
  return o;
}

// The loader proper; load_scenario_text turns any yaml-cpp exception that escapes it into an
// InputError with the YAML position, so that no malformed input ends as an internal error.
static Scenario load_text(const std::string& text, const std::string& display_name,
                          const std::vector<Override>& overrides) {
  Loader l;
  l.file = display_name;
  Scenario sc;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    SourceLocation s{display_name, e.mark.line + 1, e.mark.column + 1, ""};
    throw InputError(s, "", fmt::format("YAML syntax: {}", e.msg));
  }
  if (!root || root.IsNull())
    throw InputError(SourceLocation{display_name}, "",
                     "the file is empty (no keys; a scenario needs at least materials, target and time)");
  if (!root.IsMap())
    throw InputError(l.loc(root, ""), "", "a scenario must be a map of keys (materials, target, time, ...)");
  if (root["study"] && !root["target"])
    throw InputError(l.loc(root["study"], "study"), "study",
                     "this is a study file (docs/studies.md): run it with `pdlee study FILE`");
  // `--set include=FILE` replaces the scenario's include; its paths are relative to the working folder.
  std::vector<Override> rest;
  for (const auto& o : overrides) {
    if (o.path != "include") {
      rest.push_back(o);
      continue;
    }
    YAML::Node v;
    try {
      v = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw InputError(SourceLocation{display_name, 0, 0, "--set include"}, "include",
                       fmt::format("cannot read value '{}': {}", o.value, e.msg));
    }
    YAML::Node abs = v.IsSequence() ? YAML::Node(YAML::NodeType::Sequence) : YAML::Node();
    auto absolute = [](const YAML::Node& n) {
      return n.IsScalar() ? YAML::Node(std::filesystem::absolute(n.Scalar()).lexically_normal().string()) : n;
    };
    if (v.IsSequence())
      for (const auto& n : v) abs.push_back(absolute(n));
    else
      abs = absolute(v);
    root["include"] = abs;
    l.overridden["include"] = "include";
  }
  std::vector<std::string> chain{std::filesystem::path(display_name).lexically_normal().string()};
  root = expand_includes(root, display_name, l, chain, sc.included_files);
  for (const auto& o : rest) apply_override(root, o, l);

  sc.source_file = display_name;
  YAML::Node out(YAML::NodeType::Map);
  MapReader top(l, root, "", "", out);
  sc.name = top.opt_string("name").value_or(base_name(display_name));
  top.set_out("name", sc.name);
  sc.description = top.opt_string("description").value_or("");
  (void)top.raw("derived");  // resolved.yaml can be run again

  if (!top.has("materials"))
    top.fail("materials", fmt::format("required key is missing ({})", find_key("materials")->help));
  auto mats = top.map("materials");
  for (auto& [name, m] : mats.named_maps()) {
    MaterialSpec ms;
    ms.name = name;
    ms.where = m.where();
    ms.density = m.quantity("density");
    ms.youngs_modulus = m.quantity("youngs_modulus");
    ms.poisson_ratio = m.number("poisson_ratio");
    ms.fracture_energy = m.opt_quantity("fracture_energy");
    ms.critical_stretch = m.opt_number("critical_stretch");
    if (ms.fracture_energy && ms.critical_stretch)
      m.fail("critical_stretch", "give fracture_energy or critical_stretch, not both");
    ms.micromodulus = m.opt_quantity("micromodulus");
    ms.compressive_yield_stretch = m.opt_number("compressive_yield_stretch");
    ms.alpha = m.number("alpha");
    m.finish();
    sc.materials.push_back(ms);
  }
  if (sc.materials.empty()) mats.fail("", "at least one material is required");
  if (sc.materials.size() > 250) mats.fail("", "at most 250 materials are supported");
  mats.finish();

  for (auto& i : top.list("interfaces")) {
    InterfaceSpec is;
    is.where = i.where();
    auto names = i.string_list("between");
    if (names.size() != 2) i.fail("between", "expected exactly two material names");
    for (auto& n : names)
      if (sc.material_index(n) < 0) {
        std::vector<std::string> known;
        for (auto& m : sc.materials) known.push_back(m.name);
        i.fail("between", fmt::format("unknown material '{}'{}", n, did_you_mean(n, known)));
      }
    if (names[0] == names[1])
      i.fail("between", fmt::format("'{}' is given twice: an interface joins two different materials", names[0]));
    for (const auto& prev : sc.interfaces)
      if ((prev.a == names[0] && prev.b == names[1]) || (prev.a == names[1] && prev.b == names[0]))
        i.fail("between",
               fmt::format("the interface {}/{} is already given{}", names[0], names[1],
                           prev.where.line > 0 ? fmt::format(" at line {}", prev.where.line) : std::string()));
    is.a = names[0];
    is.b = names[1];
    is.fracture_energy = i.opt_quantity("fracture_energy");
    is.critical_stretch = i.opt_number("critical_stretch");
    if (is.fracture_energy && is.critical_stretch)
      i.fail("critical_stretch", "give fracture_energy or critical_stretch, not both");
    i.finish();
    sc.interfaces.push_back(is);
  }

  read_target(top.map("target"), sc);
  read_pd(top.map("pd"), sc.pd);
  {
    auto t = top.map("time");
    sc.time.end = t.quantity("end");
    sc.time.max_step = t.opt_quantity("max_step");
    sc.time.safety = t.number("safety");
    sc.time.step_where = t.where("step");
    sc.time.safety_where = t.where("safety");
    sc.time.step = t.opt_quantity("step");
    sc.time.allow_unstable_step = t.boolean("allow_unstable_step");
    sc.time.energy_tolerance = t.number("energy_tolerance");
    sc.time.contact_aware = t.enumeration("adaptive") == "contact_aware";
    sc.time.steps_per_contact = t.number("steps_per_contact");
    if (sc.time.step && sc.time.step > sc.time.end) t.fail("step", "the step is longer than the whole run");
    sc.time.stop_when_settled = t.enumeration("stop_when") == "settled";
    {
      auto st = t.map("settle");
      sc.time.settle_window = st.quantity("window");
      sc.time.settle_break_fraction = st.number("break_fraction");
      sc.time.settle_kinetic_fraction = st.number("kinetic_fraction");
      sc.time.settle_clearance = st.number("clearance");
      if (sc.time.stop_when_settled && sc.time.settle_window >= sc.time.end)
        st.fail("window",
                fmt::format("the window ({:.4g} s) is not shorter than time.end ({:.4g} s): the run could never "
                            "settle (no run settles before one window)",
                            sc.time.settle_window, sc.time.end));
      st.finish();
    }
    t.finish();
  }
  for (auto& r : top.list("indenters")) {
    IndenterSpec in;
    in.center = r.vec3("center");
    in.velocity = r.opt_vec3("velocity").value();
    in.radius = r.quantity("radius");
    in.stiffness = r.quantity("stiffness");
    r.finish();
    sc.indenters.push_back(in);
  }
  for (auto& r : top.list("impactors")) {
    ImpactorSpec im;
    im.material = *r.opt_string("material");
    if (sc.material_index(im.material) < 0) {
      std::vector<std::string> names;
      for (auto& mm : sc.materials) names.push_back(mm.name);
      r.fail("material", fmt::format("unknown material '{}'{}", im.material, did_you_mean(im.material, names)));
    }
    im.diameter = r.quantity("diameter");
    im.spin = r.opt_vec3("spin").value();
    // (where the start is given: a start-up check that needs the particles names it)
    const std::string placed = r.has("aim") ? "aim" : "position";
    im.where = r.where(placed);
    im.key = r.path_of(placed);
    if (r.has("aim")) {
      if (r.has("position")) r.fail("position", "give either position or aim, not both");
      if (r.has("velocity")) r.fail("velocity", "aim sets the velocity; leave velocity out");
      auto a = r.map("aim");
      const ShapeSpec& sh = sc.target.shape;
      std::optional<AimedStart> start;
      if (a.has("point")) {
        start = aim_at_point(a, sc.target, 0.5 * im.diameter);
      } else {
        if (sh.type != ShapeSpec::Type::LeadingEdge)
          a.fail("",
                 "aim needs aim.point (a point on the target's surface) unless the target is a leading_edge "
                 "(or give position and velocity)");
        for (const char* k : {"normal", "direction"})
          if (a.has(k))
            a.fail(k, fmt::format("aim.{} goes with aim.point; on the leading edge without a point, offset and line "
                                  "place the aim",
                                  k));
        AimSpec aim;
        aim.speed = a.quantity("speed");
        aim.angle = a.quantity("angle");
        aim.offset = a.quantity("offset");
        aim.gap = a.quantity("gap");
        aim.launch_time = a.quantity("launch_time");
        aim.across = a.enumeration("line") == "across";
        a.finish();
        start = aim_start(sh, aim, 0.5 * im.diameter);
        if (!start) r.fail("aim", "the aim point lies outside the section");
      }
      im.position = start->position;
      im.velocity = start->velocity;
      im.aim_point = start->point;
      im.aim_normal = start->normal;
      im.aimed = true;
    } else {
      im.position = r.vec3("position");
      im.velocity = r.opt_vec3("velocity").value();
    }
    r.finish();
    sc.impactors.push_back(im);
  }
  for (auto& r : top.list("walls")) {
    WallSpec w;
    w.point = r.vec3("point");
    w.normal = r.vec3("normal");
    if (norm(w.normal) == 0) r.fail("normal", "normal must not be zero");
    w.normal = normalized(w.normal);
    w.material = *r.opt_string("material");
    if (sc.material_index(w.material) < 0) r.fail("material", fmt::format("unknown material '{}'", w.material));
    r.finish();
    sc.walls.push_back(w);
  }
  {
    auto c = top.map("contact");
    sc.contact.restitution = c.number("restitution");
    sc.contact.friction = c.number("friction");
    sc.contact.pair_radius = c.enumeration("effective_radius") == "pair";
    sc.contact.pair_mass = c.enumeration("effective_mass") == "pair";
    sc.contact.clip_attraction = c.boolean("clip_attraction");
    sc.contact.grain_restitution = c.enumeration("restitution_of") == "grain";
    sc.contact.damping = c.enumeration("damping");
    sc.contact.tangential = c.enumeration("tangential");
    sc.contact.rolling = c.enumeration("rolling");
    sc.contact.averaging = c.enumeration("averaging") == "spheres_per_particle"
                               ? ContactSpec::Averaging::SpheresPerParticle
                               : ContactSpec::Averaging::ParticlesPerSphere;
    sc.contact.rolling_friction = c.number("rolling_friction");
    sc.contact.skin = c.number("skin");
    if (const auto bad = ContactLaw::rejects(sc.contact)) c.fail(bad->key, bad->message);
    c.finish();
  }
  read_output(top.map("output"), sc.output);
  {
    auto m = top.map("metrics");
    sc.damage_threshold = m.number("damage_threshold");
    const std::string mass = m.enumeration("mass");
    sc.mass_convention = mass == "sphere" ? MassConvention::Sphere
                         : mass == "cell" ? MassConvention::Cell
                                          : MassConvention::Particle;
    sc.average_window = m.number("average_window");
    sc.peaks_every_step = m.enumeration("peaks") == "every_step";
    m.finish();
  }
  top.finish();
  YAML::Emitter em;
  em << out;
  sc.resolved_yaml = em.c_str();
  return sc;
}

Scenario load_scenario_text(const std::string& text, const std::string& display_name,
                            const std::vector<Override>& overrides) {
  try {
    return load_text(text, display_name, overrides);
  } catch (const YAML::Exception& e) {
    SourceLocation s{display_name};
    if (e.mark.line >= 0) {
      s.line = e.mark.line + 1;
      s.column = e.mark.column + 1;
    }
    throw InputError(s, "", fmt::format("YAML: {}", e.msg));
  }
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(SourceLocation{path}, "", "this is a folder, not a scenario file");
  std::ifstream in(path);
  if (!in) throw InputError(SourceLocation{path, 0, 0, ""}, "", "cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path}, "", "cannot read the scenario file");
  return load_scenario_text(ss.str(), path, overrides);
}

}  // namespace pdlee
