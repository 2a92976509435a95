#include "galileo/core/config.hpp"

#include "config_node.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include "galileo/core/constants.hpp"

namespace galileo {

namespace {

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string item_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// Number syntax accepted: decimal floats and YAML 1.2 core infinities/NaN. Refuses what
// strtod would also take (hex floats, "infinity", trailing junk).
bool parse_number(const std::string& s, double* out) {
  static const std::vector<std::string> pos_inf = {".inf", "+.inf", ".Inf", "+.Inf",
                                                   ".INF", "+.INF", "inf",  "+inf"};
  static const std::vector<std::string> neg_inf = {"-.inf", "-.Inf", "-.INF", "-inf"};
  static const std::vector<std::string> nan = {".nan", ".NaN", ".NAN", "nan", "NaN"};
  if (std::find(pos_inf.begin(), pos_inf.end(), s) != pos_inf.end()) {
    *out = kInfinity;
    return true;
  }
  if (std::find(neg_inf.begin(), neg_inf.end(), s) != neg_inf.end()) {
    *out = -kInfinity;
    return true;
  }
  if (std::find(nan.begin(), nan.end(), s) != nan.end()) {
    *out = kNaN;
    return true;
  }
  if (s.empty()) return false;
  for (char c : s) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' ||
          c == 'e' || c == 'E'))
      return false;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  // Past the largest double (1e309) strtod gives +-HUGE_VAL, which the readers then call out
  // of range; below the smallest, the nearest (0 or a denormal), which is what was meant.
  *out = v;
  return true;
}

// Equal shortest texts: equal values of one sign, or both NaN.
bool same_number(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return a == b && std::signbit(a) == std::signbit(b);
}

// A packed sequence whose every value passes `ok`: readers return the values as they are
// (any other goes through its items, for the item's own message).
template <class Ok>
bool packed_and(const Config::Node& n, Ok ok) {
  return n.packed && std::all_of(n.values.begin(), n.values.end(), ok);
}

}  // namespace

Config::Config() : node_(std::make_shared<Node>()) {}
Config::Config(std::shared_ptr<Node> node) : node_(std::move(node)) {}

Config Config::scalar(std::string text, SourceLocation where) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kScalar;
  n->text = std::move(text);
  n->where = std::move(where);
  return Config(n);
}

Config Config::sequence(SourceLocation where) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kSequence;
  n->where = std::move(where);
  return Config(n);
}

Config Config::map(SourceLocation where) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kMap;
  n->where = std::move(where);
  return Config(n);
}

Config Config::number(double value) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kScalar;
  n->numeric = true;
  n->value = value;
  return Config(n);
}

Config Config::numbers(const std::vector<double>& values) {
  auto n = std::make_shared<Node>();
  n->kind = Kind::kSequence;
  n->packed = true;
  n->values = values;
  return Config(n);
}

const std::string& Config::Node::scalar_text() {
  if (numeric && text.empty()) {
    if (std::isinf(value)) {
      text = value > 0 ? ".inf" : "-.inf";
    } else if (std::isnan(value)) {
      text = ".nan";
    } else {
      // The shortest text that reads back as the same double.
      char buf[40];
      const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, value);
      text.assign(buf, r.ptr);
    }
  }
  return text;
}

std::vector<Config>& Config::Node::sequence_items(const std::shared_ptr<Node>& self) {
  if (self->packed) {
    self->packed = false;
    self->items.reserve(self->values.size());
    for (double v : self->values) {
      Config c = number(v);
      c.node_->parent = self;
      c.node_->index = static_cast<long>(self->items.size());
      self->items.push_back(std::move(c));
    }
    self->values.clear();
  }
  return self->items;
}

bool Config::Node::same_scalar(Node& a, Node& b) {
  return a.numeric && b.numeric ? same_number(a.value, b.value)
                                : a.scalar_text() == b.scalar_text();
}

Config::Kind Config::kind() const { return node_->kind; }

void Config::Node::refresh_path() {
  const std::shared_ptr<Node> p = parent.lock();
  if (!p) return;
  p->refresh_path();
  where.path = index >= 0 ? item_path(p->where.path, static_cast<std::size_t>(index))
                          : child_path(p->where.path, key);
}

const SourceLocation& Config::location() const {
  node_->refresh_path();
  return node_->where;
}

void Config::adopt(const Config& c, const std::string& key, long index) const {
  c.node_->parent = node_;
  c.node_->key = key;
  c.node_->index = index;
}

std::string Config::kind_name() const {
  switch (node_->kind) {
    case Kind::kNull:
      return "null";
    case Kind::kScalar:
      return "'" + node_->scalar_text() + "'";
    case Kind::kSequence:
      return "a sequence";
    case Kind::kMap:
      return "a map";
  }
  return "?";
}

Config& Config::set(const std::string& key, Config value) {
  if (node_->kind == Kind::kNull) node_->kind = Kind::kMap;
  if (node_->kind != Kind::kMap) fail("cannot set key '" + key + "' on " + kind_name());
  adopt(value, key, -1);
  if (value.node_->where.file.empty()) value.node_->where.file = node_->where.file;
  for (auto& e : node_->entries) {
    if (e.first == key) {
      e.second = std::move(value);
      return *this;
    }
  }
  node_->entries.emplace_back(key, std::move(value));
  return *this;
}

void Config::set_path(const std::string& path, Config value) {
  // Steps: a key (index < 0) or an item.
  struct Step {
    std::string key;
    long index = -1;
  };
  std::vector<Step> steps;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) {
    throw Error("'" + path + "' is not a key path (" + why + ", at character " +
                std::to_string(i + 1) +
                "): write keys separated by '.' and items as [i], "
                "e.g. phases[0].segments");
  };
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      const std::string digits = path.substr(i + 1, close == std::string::npos ? 0 : close - i - 1);
      if (close == std::string::npos || digits.empty() ||
          digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9)
        bad("an item is [digits]");
      steps.push_back({"", std::stol(digits)});
      i = close + 1;
      if (i < path.size() && path[i] != '.' && path[i] != '[') bad("expected '.' or '['");
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) bad("an empty key");
    steps.push_back({key, -1});
    i = end == std::string::npos ? path.size() : end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) bad("an empty key");
    }
  }
  if (steps.empty()) bad("an empty key");
  std::string walked;
  Config cur = *this;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const bool last = k + 1 == steps.size();
    const std::string here = walked.empty() ? "the file" : "'" + walked + "'";
    if (s.index >= 0) {
      if (cur.kind() != Kind::kSequence)
        throw Error(here + " is " + (cur.is_null() ? "null" : "a " + cur.kind_name()) +
                    ", not a list: no item [" + std::to_string(s.index) + "]");
      std::vector<Config>& items = Node::sequence_items(cur.node_);
      if (s.index >= static_cast<long>(items.size()))
        throw Error(here + " has " + std::to_string(items.size()) + " items: no item [" +
                    std::to_string(s.index) + "]");
      walked += "[" + std::to_string(s.index) + "]";
      if (last) {
        cur.adopt(value, std::string(), s.index);
        items[s.index] = value;
        return;
      }
      cur = items[s.index];
      continue;
    }
    if (!cur.is_null() && !cur.is_map())
      throw Error(here + " is " + (cur.is_scalar() ? "the scalar " : "a ") + cur.kind_name() +
                  ", not a map: no key '" + s.key + "'");
    walked += (walked.empty() ? "" : ".") + s.key;
    if (last) {
      cur.set(s.key, value);
      return;
    }
    Config next;
    bool found = false;
    for (const auto& e : cur.node_->entries)
      if (e.first == s.key) {
        next = e.second;
        found = true;
      }
    if (!found) {
      next = Config::map(value.location());
      cur.set(s.key, next);
    }
    cur = next;
  }
}

Config& Config::set(const std::string& key, double value) { return set(key, number(value)); }
Config& Config::set(const std::string& key, const std::string& value) {
  return set(key, scalar(value));
}
Config& Config::set(const std::string& key, const char* value) { return set(key, scalar(value)); }
Config& Config::set(const std::string& key, const std::vector<double>& values) {
  return set(key, numbers(values));
}

void Config::push_back(Config value) {
  if (node_->kind == Kind::kNull) node_->kind = Kind::kSequence;
  if (node_->kind != Kind::kSequence) fail("cannot append to " + kind_name());
  std::vector<Config>& items = Node::sequence_items(node_);
  adopt(value, std::string(), static_cast<long>(items.size()));
  items.push_back(std::move(value));
}

Config Config::clone() const {
  auto n = std::make_shared<Node>();
  n->kind = node_->kind;
  n->text = node_->text;
  n->numeric = node_->numeric;
  n->value = node_->value;
  n->packed = node_->packed;
  n->values = node_->values;
  node_->refresh_path();
  n->where = node_->where;
  n->key_where = node_->key_where;
  n->text_offset = node_->text_offset;
  Config out(n);
  for (const auto& [key, value] : node_->entries) {
    Config c = value.clone();
    out.adopt(c, key, -1);
    n->entries.emplace_back(key, std::move(c));
  }
  for (const Config& item : node_->items) {
    Config c = item.clone();
    out.adopt(c, std::string(), static_cast<long>(n->items.size()));
    n->items.push_back(std::move(c));
  }
  return out;
}

bool Config::has(const std::string& key) const {
  if (node_->kind != Kind::kMap) return false;
  for (const auto& e : node_->entries)
    if (e.first == key) return true;
  return false;
}

const Config* Config::find(const std::string& key) const {
  if (node_->kind == Kind::kNull) {
    // An absent section ("costs:" with nothing) behaves as an empty map.
    if (std::find(node_->known.begin(), node_->known.end(), key) == node_->known.end())
      node_->known.push_back(key);
    return nullptr;
  }
  if (node_->kind != Kind::kMap)
    fail("expected a map (looking up '" + key + "'), got " + kind_name());
  if (std::find(node_->known.begin(), node_->known.end(), key) == node_->known.end())
    node_->known.push_back(key);
  for (const auto& e : node_->entries) {
    if (e.first == key) {
      e.second.node_->used = true;
      return &e.second;
    }
  }
  return nullptr;
}

const Config& Config::at(const std::string& key) const {
  const Config* c = find(key);
  if (c == nullptr) fail("missing required key '" + key + "'");
  return *c;
}

std::vector<std::string> Config::keys() const {
  std::vector<std::string> out;
  for (const auto& e : node_->entries) out.push_back(e.first);
  return out;
}

std::size_t Config::size() const {
  if (node_->kind == Kind::kSequence)
    return node_->packed ? node_->values.size() : node_->items.size();
  if (node_->kind == Kind::kMap) return node_->entries.size();
  return 0;
}

const Config& Config::operator[](std::size_t index) const {
  if (node_->kind != Kind::kSequence) fail("expected a sequence, got " + kind_name());
  const std::vector<Config>& items = Node::sequence_items(node_);
  if (index >= items.size())
    fail("index " + std::to_string(index) + " out of range (size " + std::to_string(items.size()) +
         ")");
  return items[index];
}

const std::string& Config::as_string() const {
  if (node_->kind != Kind::kScalar) fail("expected a string, got " + kind_name());
  return node_->scalar_text();
}

double Config::as_double() const {
  if (node_->kind != Kind::kScalar) fail("expected a number, got " + kind_name());
  double v = node_->value;
  if (!node_->numeric && !parse_number(node_->text, &v))
    fail("expected a number, got '" + node_->text + "'");
  if (!std::isfinite(v)) {
    const std::string& s = node_->scalar_text();
    if (std::isinf(v) && s.find_first_of("0123456789") != std::string::npos)
      fail("'" + s + "' is out of range: a number is at most 1.8e308 in magnitude");
    fail("expected a finite number, got '" + s + "'");
  }
  return v;
}

int Config::as_int() const {
  if (node_->kind != Kind::kScalar) fail("expected an integer, got " + kind_name());
  const std::string& s = node_->scalar_text();
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  double d = errno == ERANGE ? kInfinity : static_cast<double>(v);
  // An integral number in another notation (1e6, 100000.0) is that integer; one past the
  // largest double (1e309) is out of range as well, not "not an integer".
  if (s.empty() || end != s.c_str() + s.size()) {
    errno = 0;
    const double wide = std::strtod(s.c_str(), &end);
    if (!s.empty() && end == s.c_str() + s.size() && errno == ERANGE && std::isinf(wide))
      d = wide;
    else if (!parse_number(s, &d) || !std::isfinite(d) || d != std::floor(d))
      fail("expected an integer, got '" + s + "'");
  }
  if (d > std::numeric_limits<int>::max() || d < std::numeric_limits<int>::min())
    fail("'" + s + "' is out of range: an integer here is at most " +
         std::to_string(std::numeric_limits<int>::max()) + " in magnitude");
  return static_cast<int>(d);
}

bool Config::as_bool() const {
  if (node_->kind == Kind::kScalar) {
    const std::string& s = node_->scalar_text();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  fail("expected true or false, got " + kind_name());
}

double Config::as_bound(double null_value) const {
  if (node_->kind == Kind::kNull) return null_value;
  if (node_->kind != Kind::kScalar) fail("expected a number or null, got " + kind_name());
  double v = node_->value;
  if ((!node_->numeric && !parse_number(node_->text, &v)) || std::isnan(v))
    fail("expected a number or null, got '" + node_->scalar_text() + "'");
  return v;
}

std::vector<double> Config::as_vector(int expected_size) const {
  if (node_->kind != Kind::kSequence) fail("expected a sequence of numbers, got " + kind_name());
  if (expected_size >= 0 && static_cast<int>(size()) != expected_size)
    fail("expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(size()));
  if (packed_and(*node_, [](double v) { return std::isfinite(v); })) return node_->values;
  std::vector<double> out;
  for (const auto& item : Node::sequence_items(node_)) out.push_back(item.as_double());
  return out;
}

std::vector<double> Config::as_bounds(int expected_size, double null_value) const {
  if (node_->kind != Kind::kSequence)
    return std::vector<double>(static_cast<std::size_t>(expected_size), as_bound(null_value));
  if (static_cast<int>(size()) != expected_size)
    fail("expected " + std::to_string(expected_size) + " bounds, got " + std::to_string(size()));
  if (packed_and(*node_, [](double v) { return !std::isnan(v); })) return node_->values;
  std::vector<double> out;
  for (const auto& item : Node::sequence_items(node_)) out.push_back(item.as_bound(null_value));
  return out;
}

std::vector<std::string> Config::as_strings() const {
  if (node_->kind == Kind::kScalar) return {node_->scalar_text()};
  if (node_->kind != Kind::kSequence) fail("expected a list of names, got " + kind_name());
  std::vector<std::string> out;
  for (const auto& item : Node::sequence_items(node_)) out.push_back(item.as_string());
  return out;
}

std::vector<double> Config::as_optional_vector(int expected_size) const {
  if (node_->kind != Kind::kSequence) fail("expected a sequence, got " + kind_name());
  if (static_cast<int>(size()) != expected_size)
    fail("expected " + std::to_string(expected_size) + " entries, got " + std::to_string(size()));
  if (packed_and(*node_, [](double v) { return std::isfinite(v); })) return node_->values;
  std::vector<double> out;
  for (const auto& item : Node::sequence_items(node_))
    out.push_back(item.is_null() ? kNaN : item.as_double());
  return out;
}

double Config::get(const std::string& key, double fallback) const {
  const Config* c = find(key);
  return c ? c->as_double() : fallback;
}
int Config::get(const std::string& key, int fallback) const {
  const Config* c = find(key);
  return c ? c->as_int() : fallback;
}
bool Config::get(const std::string& key, bool fallback) const {
  const Config* c = find(key);
  return c ? c->as_bool() : fallback;
}
std::string Config::get(const std::string& key, const std::string& fallback) const {
  const Config* c = find(key);
  return c ? c->as_string() : fallback;
}
std::string Config::get(const std::string& key, const char* fallback) const {
  return get(key, std::string(fallback));
}
std::vector<double> Config::get(const std::string& key, const std::vector<double>& fallback,
                                int expected_size) const {
  const Config* c = find(key);
  return c ? c->as_vector(expected_size) : fallback;
}

bool Config::same_content(const Config& other) const {
  Node &a = *node_, &b = *other.node_;
  if (&a == &b) return true;
  if (a.kind != b.kind || a.where.file != b.where.file || a.entries.size() != b.entries.size() ||
      size() != other.size())
    return false;
  if (a.kind == Kind::kScalar) return Node::same_scalar(a, b);
  if (a.packed && b.packed)
    return std::equal(a.values.begin(), a.values.end(), b.values.begin(), same_number);
  for (std::size_t i = 0; i < a.entries.size(); ++i)
    if (a.entries[i].first != b.entries[i].first ||
        !a.entries[i].second.same_content(b.entries[i].second))
      return false;
  const std::vector<Config>&ai = Node::sequence_items(node_),
        &bi = Node::sequence_items(other.node_);
  for (std::size_t i = 0; i < ai.size(); ++i)
    if (!ai[i].same_content(bi[i])) return false;
  return true;
}

void Config::mark_used() const {
  node_->used = true;
  for (const auto& e : node_->entries) e.second.mark_used();
  for (const auto& i : node_->items) i.mark_used();
}

void Config::check_all_used() const {
  for (const auto& e : node_->entries) {
    if (!e.second.node_->used) {
      SourceLocation where = e.second.node_->key_where;
      if (where.file.empty()) where = e.second.location();
      where.path = location().path;
      throw Error(where, "unknown key '" + e.first + "'" + did_you_mean(e.first, node_->known));
    }
    e.second.check_all_used();
  }
  for (const auto& i : node_->items) i.check_all_used();
}

void Config::fail(const std::string& message) const { throw Error(location(), message); }

std::string Config::where() const { return location().to_string(); }

SourceLocation Config::location_of_character(std::size_t k) const {
  SourceLocation loc = location();
  if (node_->kind == Kind::kScalar && node_->text_offset >= 0 && loc.column > 0 &&
      k <= node_->text.size())
    loc.column += node_->text_offset + static_cast<int>(k);
  return loc;
}

}  // namespace galileo
