// A deterministic mutation fuzzer for the files rnsim reads: URDFs, composition files and plan
// configurations. Seeds: every URDF under models/ and tests/models/, every YAML file under
// models/examples/. Mutant i of a run is a function of (--seed, i) alone, so `--count N --seed S`
// is the same N inputs on every machine; --seconds stops earlier by the clock. Each mutant is
// written into a copy of the seed's folder (relative paths in it resolve as beside the seed) and
// judged by tests/fuzz/cli_inputs.hpp. A finding is printed with the seed, the mutations and the
// mutant's file (FINDINGS/finding-K-KIND-SEED); a crash, a sanitizer report or a hang (--timeout)
// saves the mutant before the process ends. Exit 0: no finding; 1: findings; 2: bad usage.
//
//   rnsim_fuzz_inputs --root SRC [--seconds S] [--count N] [--first N] [--seed N]
//                     [--findings DIR] [--timeout S] [--verbose]
//   rnsim_fuzz_inputs --replay FILE --kind urdf|compose|plan   (judge one file, as found)
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/plan_config.hpp"
#include "tests/fuzz/cli_inputs.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define RNSIM_FUZZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RNSIM_FUZZ_ASAN 1
#endif
#endif
#ifdef RNSIM_FUZZ_ASAN
#include <sanitizer/common_interface_defs.h>
#endif

namespace fs = std::filesystem;
using rnsim::fuzz::InputKind;

namespace {

// ---- a small deterministic generator (splitmix64: the same numbers on every platform) ----
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool chance(int percent) { return below(100) < static_cast<std::size_t>(percent); }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[below(v.size())]; }
};

struct Seed {
  std::string name;  // relative to the source root: "models/examples/paper_plan.yaml"
  InputKind kind;
  std::string text;
};

// ---- what the mutations insert ----
// the most a repetition adds to a mutant (a value repeated, an element copied): larger inputs
// only measure the parser's linear speed (a 160 MB mutant took 14 s)
constexpr std::size_t kMaxGrowth = std::size_t{4} << 20;

const std::vector<std::string> kExtremeNumbers = {
    "1e308", "-1e308", "1.8e308", "-0", "0", "nan", "NaN", "-nan", "inf", "-inf", "Infinity", ".inf", "-.inf",
    ".nan", "1e-320", "4.9e-324", "-1e-320", "99999999999999999999", "18446744073709551616",
    "9223372036854775807", "-9223372036854775808", "2147483648", "-2147483649", "4294967296", "-1", "",
    "1e400", "0x1p-1074", "0x10", "1_000", ".", "+", "1,2", "1e", "--1", "0.0.0", " ", "\"\"", "~", "null"};

const std::vector<std::string> kNonUtf8 = {"\xC3\x28", "\xE2\x82", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xC0\xAF",
                                           "\xFF", "\xFE\xFF", std::string(1, '\0'), "\xE9", "\x80\x80\x80"};

const std::vector<std::string> kXmlTokens = {
    "<", ">", "/>", "</", "\"", "'", "=", "<!--", "-->", "<![CDATA[", "]]>", "&amp;", "&#0;", "&#x110000;", "&bogus;",
    "<?xml version=\"1.0\"?>", "<!DOCTYPE robot [<!ENTITY a \"aaaaaaaa\">]>", "<robot name=\"r\">", "</robot>",
    "<link name=\"extra\"/>", "<link name=\"\"/>", "<link>", "</link>", "<joint name=\"jx\" type=\"revolute\">",
    "</joint>", "<parent link=\"base\"/>", "<child link=\"base\"/>", "<axis xyz=\"0 0 0\"/>",
    "<limit lower=\"1\" upper=\"-1\" effort=\"-1\" velocity=\"0\"/>", "<mimic joint=\"\" multiplier=\"0\"/>",
    "<mimic joint=\"arm_a_joint1\" multiplier=\"1e308\" offset=\"-1e308\"/>", "<inertial>", "</inertial>",
    "<mass value=\"0\"/>", "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
    "<origin xyz=\"1e308 1e308 1e308\" rpy=\"1e308 0 0\"/>", "type=\"fixed\"", "type=\"continuous\"",
    "type=\"prismatic\"", "xmlns:xacro=\"x\"", "${x}", " ", "\n", "\t"};

const std::vector<std::string> kYamlTokens = {
    ":", ": ", "- ", "-", "[", "]", "{", "}", ",", "&a ", "*a", "*b", "!!binary ", "!!str ", "!!int ", "!!map ",
    "? ", "|", ">", "#", "\t", "---\n", "...\n", "<<: *a\n", "'", "\"", "\\", "%YAML 1.2\n", "\n", "  ", "~",
    "{a: 1}: 2\n", "[1, 2]: 3\n", "? [x]\n: y\n", "!<tag:x> "};

const std::vector<std::string> kComposeKeys = {"name", "base", "arms", "urdf", "prefix", "mount", "xyz", "rpy",
                                               "mass", "box", "inertia", "parent", "link", "com"};

// ---- locating pieces of the text ----
struct Span {
  std::size_t begin = 0, end = 0;  // [begin, end)
};

bool isNumberStart(const std::string& t, std::size_t i) {
  const char c = t[i];
  if (c >= '0' && c <= '9') return i == 0 || !(std::isalnum(static_cast<unsigned char>(t[i - 1])) || t[i - 1] == '_');
  return (c == '-' || c == '+' || c == '.') && i + 1 < t.size() && t[i + 1] >= '0' && t[i + 1] <= '9' &&
         (i == 0 || !std::isalnum(static_cast<unsigned char>(t[i - 1])));
}

std::vector<Span> numbers(const std::string& t) {
  std::vector<Span> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!isNumberStart(t, i)) continue;
    std::size_t j = i + 1;
    while (j < t.size() && (std::isdigit(static_cast<unsigned char>(t[j])) || t[j] == '.' || t[j] == 'e' ||
                            t[j] == 'E' || ((t[j] == '-' || t[j] == '+') && (t[j - 1] == 'e' || t[j - 1] == 'E'))))
      ++j;
    out.push_back({i, j});
    i = j;
  }
  return out;
}

// quoted XML attribute values and YAML scalars after "key: "
std::vector<Span> values(const std::string& t) {
  std::vector<Span> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '"') {
      const std::size_t j = t.find('"', i + 1);
      if (j == std::string::npos) break;
      out.push_back({i + 1, j});
      i = j;
    } else if (t[i] == ':' && i + 1 < t.size() && t[i + 1] == ' ') {
      std::size_t b = i + 2, e = b;
      while (e < t.size() && t[e] != '\n' && t[e] != '#' && t[e] != ',' && t[e] != ']' && t[e] != '}') ++e;
      if (e > b) out.push_back({b, e});
    }
  }
  return out;
}

// XML attributes ( name="value") with their leading space
std::vector<Span> attributes(const std::string& t) {
  std::vector<Span> out;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if (t[i] != ' ' || !std::isalpha(static_cast<unsigned char>(t[i + 1]))) continue;
    std::size_t j = i + 1;
    while (j < t.size() && (std::isalnum(static_cast<unsigned char>(t[j])) || t[j] == '_' || t[j] == ':')) ++j;
    if (j + 1 >= t.size() || t[j] != '=' || t[j + 1] != '"') continue;
    const std::size_t close = t.find('"', j + 2);
    if (close == std::string::npos) break;
    out.push_back({i, close + 1});
    i = close;
  }
  return out;
}

// XML elements: <name ...>...</name> (same-name nesting counted) or <name .../>, for up to 8
// start tags picked at random (one scan each: every element of a deeply nested mutant would cost
// time quadratic in its size)
std::vector<Span> elements(const std::string& t, Rng& r) {
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i + 1 < t.size(); ++i)
    if (t[i] == '<' && std::isalpha(static_cast<unsigned char>(t[i + 1]))) starts.push_back(i);
  std::vector<Span> out;
  for (int pick = 0; pick < 8 && !starts.empty(); ++pick) {
    const std::size_t i = r.pick(starts);
    std::size_t j = i + 1;
    while (j < t.size() && (std::isalnum(static_cast<unsigned char>(t[j])) || t[j] == '_' || t[j] == ':')) ++j;
    const std::string name = t.substr(i + 1, j - i - 1);
    const std::size_t gt = t.find('>', j);
    if (gt == std::string::npos) continue;
    if (t[gt - 1] == '/') {
      out.push_back({i, gt + 1});
      continue;
    }
    // the next start and end tag of that name, each searched again only once passed
    const std::string open_tag = "<" + name, close_tag = "</" + name + ">";
    int depth = 1;
    std::size_t k = gt + 1;
    std::size_t open = t.find(open_tag, k), close = t.find(close_tag, k);
    while (depth > 0 && close != std::string::npos) {
      if (open != std::string::npos && open < close) {
        const std::size_t ogt = t.find('>', open);
        if (ogt != std::string::npos && t[ogt - 1] != '/') ++depth;
        open = t.find(open_tag, open + 1);
      } else {
        --depth;
        k = close + close_tag.size();
        close = t.find(close_tag, close + 1);
      }
    }
    if (depth == 0) out.push_back({i, k});
  }
  return out;
}

// YAML: a line with the lines below it that are indented deeper (a block), or one line
std::vector<Span> lineBlocks(const std::string& t, bool with_children) {
  std::vector<Span> out;
  auto indent = [&](std::size_t b) {
    std::size_t k = b;
    while (k < t.size() && t[k] == ' ') ++k;
    return k - b;
  };
  for (std::size_t b = 0; b < t.size();) {
    std::size_t e = t.find('\n', b);
    e = e == std::string::npos ? t.size() : e + 1;
    std::size_t end = e;
    if (with_children) {
      const std::size_t ind = indent(b);
      while (end < t.size() && (indent(end) > ind || t[end] == '\n')) {
        const std::size_t n = t.find('\n', end);
        end = n == std::string::npos ? t.size() : n + 1;
      }
    }
    if (t[b] != '#' && t[b] != '\n') out.push_back({b, end});
    b = e;
  }
  return out;
}

// ---- the mutations: each changes `t` and says what it did ----
using Mutation = std::string (*)(std::string& t, Rng& r, InputKind kind);

std::string at(std::size_t pos) { return " at byte " + std::to_string(pos); }

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 60)) {
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  return s.size() > 60 ? out + "...(" + std::to_string(s.size()) + " bytes)" : out;
}

std::string flipBit(std::string& t, Rng& r, InputKind) {
  if (t.empty()) return "flip (empty)";
  const std::size_t p = r.below(t.size());
  const int bit = static_cast<int>(r.below(8));
  t[p] = static_cast<char>(t[p] ^ (1 << bit));
  return "flip bit " + std::to_string(bit) + at(p);
}

std::string setByte(std::string& t, Rng& r, InputKind) {
  if (t.empty()) return "set (empty)";
  const std::size_t p = r.below(t.size());
  t[p] = static_cast<char>(r.below(256));
  return "set byte to " + printable(std::string(1, t[p])) + at(p);
}

std::string insertBytes(std::string& t, Rng& r, InputKind) {
  const std::size_t p = r.below(t.size() + 1);
  std::string b(1 + r.below(8), '\0');
  for (char& c : b) c = static_cast<char>(r.below(256));
  t.insert(p, b);
  return "insert bytes '" + printable(b) + "'" + at(p);
}

std::string deleteBytes(std::string& t, Rng& r, InputKind) {
  if (t.empty()) return "delete (empty)";
  const std::size_t p = r.below(t.size());
  const std::size_t n = 1 + r.below(r.chance(20) ? 256 : 16);
  t.erase(p, n);
  return "delete " + std::to_string(n) + " bytes" + at(p);
}

std::string truncate(std::string& t, Rng& r, InputKind) {
  const std::size_t p = r.below(t.size() + 1);
  t.resize(p);
  return "truncate to " + std::to_string(p) + " bytes";
}

std::string insertToken(std::string& t, Rng& r, InputKind kind) {
  const std::string& tok = r.pick(kind == InputKind::Urdf ? kXmlTokens : kYamlTokens);
  const std::size_t p = r.below(t.size() + 1);
  t.insert(p, tok);
  return "insert token '" + printable(tok) + "'" + at(p);
}

std::string deleteToken(std::string& t, Rng& r, InputKind kind) {
  const std::vector<std::string>& toks = kind == InputKind::Urdf ? kXmlTokens : kYamlTokens;
  std::vector<std::pair<std::size_t, std::size_t>> found;
  for (const std::string& tok : toks)
    for (std::size_t p = t.find(tok); !tok.empty() && p != std::string::npos; p = t.find(tok, p + 1))
      found.push_back({p, tok.size()});
  if (found.empty()) return "delete token (none)";
  const auto [p, n] = r.pick(found);
  const std::string tok = t.substr(p, n);
  t.erase(p, n);
  return "delete token '" + printable(tok) + "'" + at(p);
}

// a number replaced by an extreme value
std::string extremeNumber(std::string& t, Rng& r, InputKind) {
  const std::vector<Span> n = numbers(t);
  if (n.empty()) return "number (none)";
  const Span s = r.pick(n);
  const std::string& v = r.pick(kExtremeNumbers);
  const std::string old = t.substr(s.begin, s.end - s.begin);
  t.replace(s.begin, s.end - s.begin, v);
  return "number '" + old + "' -> '" + printable(v) + "'" + at(s.begin);
}

// a name or value made long (or empty, or with bytes that are not UTF-8)
std::string longValue(std::string& t, Rng& r, InputKind) {
  const std::vector<Span> v = values(t);
  if (v.empty()) return "value (none)";
  const Span s = r.pick(v);
  const std::string old = t.substr(s.begin, s.end - s.begin);
  std::string nv;
  switch (r.below(4)) {
    case 0: nv = old + std::string(std::size_t{1} << (8 + 2 * r.below(7)), 'x'); break;  // 256 B .. 1 MiB
    case 1: nv = ""; break;
    case 2: nv = old + r.pick(kNonUtf8); break;
    default:
      for (std::size_t k = 0, n = 1 + r.below(std::min<std::size_t>(2000, kMaxGrowth / (old.size() + 1))); k < n; ++k)
        nv += old + " ";
      break;
  }
  t.replace(s.begin, s.end - s.begin, nv);
  return "value '" + printable(old) + "' -> '" + printable(nv) + "'" + at(s.begin);
}

std::string nonUtf8(std::string& t, Rng& r, InputKind) {
  const std::string& b = r.pick(kNonUtf8);
  const std::size_t p = r.below(t.size() + 1);
  t.insert(p, b);
  return "insert non-UTF-8 '" + printable(b) + "'" + at(p);
}

std::string deepNesting(std::string& t, Rng& r, InputKind kind) {
  const std::size_t depth = std::size_t{10} << (3 * r.below(5));  // 10 .. 40960
  const std::size_t p = r.below(t.size() + 1);
  std::string open, close;
  std::string what;
  if (kind == InputKind::Urdf) {
    const char* tags[] = {"a", "link", "joint", "inertial", "robot"};
    const std::string tag = tags[r.below(5)];
    for (std::size_t k = 0; k < depth; ++k) {
      open += "<" + tag + ">";
      close += "</" + tag + ">";
    }
    what = "<" + tag + ">";
  } else {
    switch (r.below(3)) {
      case 0: open = std::string(depth, '['); close = std::string(depth, ']'); what = "["; break;
      case 1:
        for (std::size_t k = 0; k < depth; ++k) open += "{a: ";
        close = std::string(depth, '}');
        what = "{a: ";
        break;
      default:
        for (std::size_t k = 0; k < std::min<std::size_t>(depth, 2000); ++k) open += "\n" + std::string(k, ' ') + "a:";
        open += " 1\n";
        what = "indented a:";
        break;
    }
  }
  t.insert(p, open + close);
  return "nest " + std::to_string(depth) + " x '" + what + "'" + at(p);
}

std::string duplicateSpan(std::string& t, Rng& r, const std::vector<Span>& spans, const char* what) {
  if (spans.empty()) return std::string("duplicate ") + what + " (none)";
  const Span s = r.pick(spans);
  const std::string piece = t.substr(s.begin, s.end - s.begin);
  const std::size_t copies = std::min(r.chance(10) ? 1000 : 1 + r.below(2), 1 + kMaxGrowth / (piece.size() + 1));
  std::string rep;
  for (std::size_t k = 0; k < copies; ++k) rep += piece;
  t.insert(s.end, rep);
  return std::string("duplicate ") + what + " '" + printable(piece) + "' x" + std::to_string(copies) + at(s.begin);
}

std::string removeSpan(std::string& t, Rng& r, const std::vector<Span>& spans, const char* what) {
  if (spans.empty()) return std::string("remove ") + what + " (none)";
  const Span s = r.pick(spans);
  const std::string piece = t.substr(s.begin, s.end - s.begin);
  t.erase(s.begin, s.end - s.begin);
  return std::string("remove ") + what + " '" + printable(piece) + "'" + at(s.begin);
}

// an element (URDF) or a line or block (YAML) moved elsewhere
std::string moveSpan(std::string& t, Rng& r, const std::vector<Span>& spans, const char* what) {
  if (spans.empty()) return std::string("move ") + what + " (none)";
  const Span s = r.pick(spans);
  const std::string piece = t.substr(s.begin, s.end - s.begin);
  t.erase(s.begin, s.end - s.begin);
  const std::size_t p = r.below(t.size() + 1);
  t.insert(p, piece);
  return std::string("move ") + what + " '" + printable(piece) + "' to byte " + std::to_string(p);
}

std::string elementOp(std::string& t, Rng& r, InputKind kind) {
  const bool xml = kind == InputKind::Urdf;
  const std::vector<Span> s = xml ? elements(t, r) : lineBlocks(t, r.chance(50));
  const char* what = xml ? "element" : "block";
  switch (r.below(3)) {
    case 0: return duplicateSpan(t, r, s, what);
    case 1: return removeSpan(t, r, s, what);
    default: return moveSpan(t, r, s, what);
  }
}

std::string attributeOp(std::string& t, Rng& r, InputKind kind) {
  if (kind != InputKind::Urdf) {  // YAML: a line, or a mapping key
    const std::vector<Span> s = lineBlocks(t, false);
    return r.chance(50) ? duplicateSpan(t, r, s, "line") : removeSpan(t, r, s, "line");
  }
  const std::vector<Span> s = attributes(t);
  return r.chance(50) ? duplicateSpan(t, r, s, "attribute") : removeSpan(t, r, s, "attribute");
}

// a key of the file's schema with an extreme or odd value, as a new line (YAML)
std::string insertKey(std::string& t, Rng& r, InputKind kind) {
  if (kind == InputKind::Urdf) return insertToken(t, r, kind);
  const std::vector<std::string>& keys = kind == InputKind::Plan ? rnsim::configKeys() : kComposeKeys;
  std::string key = r.pick(keys);
  switch (r.below(10)) {  // now and then a key that is not a scalar
    case 0: key = "[" + key + "]"; break;
    case 1: key = "{" + key + ": 1}"; break;
    case 2: key = "? [" + key + ", x]\n:"; break;
    default: break;
  }
  std::string value;
  switch (r.below(5)) {
    case 0: value = r.pick(kExtremeNumbers); break;
    case 1: value = "[" + r.pick(kExtremeNumbers) + ", " + r.pick(kExtremeNumbers) + "]"; break;
    case 2: value = "{" + r.pick(kExtremeNumbers) + ": " + r.pick(kExtremeNumbers) + "}"; break;
    case 3: value = "{arm_a_joint1: " + r.pick(kExtremeNumbers) + ", [x]: [arm_b_joint1]}"; break;
    default: value = "auto"; break;
  }
  // before a line, indented as that line (a key of the mapping the line is in)
  const std::vector<Span> lines = lineBlocks(t, false);
  const std::size_t p = lines.empty() ? t.size() : r.pick(lines).begin;
  const std::size_t indent = t.find_first_not_of(' ', p) == std::string::npos ? 0 : t.find_first_not_of(' ', p) - p;
  const std::string line = std::string(indent, ' ') + key + ": " + value + "\n";
  t.insert(p, line);
  return "insert line '" + printable(line) + "'" + at(p);
}

const std::vector<std::pair<const char*, Mutation>> kMutations = {
    {"flip", flipBit},       {"set", setByte},          {"insert", insertBytes},   {"delete", deleteBytes},
    {"truncate", truncate},  {"token+", insertToken},   {"token-", deleteToken},   {"number", extremeNumber},
    {"value", longValue},    {"utf8", nonUtf8},         {"nest", deepNesting},     {"element", elementOp},
    {"attribute", attributeOp}, {"key", insertKey},
};

// ---- the seeds ----
InputKind yamlKind(const std::string& text) {
  // a composition file has arms: as a list (or a base:); a plan configuration has model: / q0:
  return text.find("\nbase:") != std::string::npos || text.find("\narms:\n") != std::string::npos
             ? InputKind::Compose
             : InputKind::Plan;
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
}

std::vector<Seed> loadSeeds(const fs::path& root) {
  std::vector<Seed> seeds;
  for (const char* dir : {"models", "tests/models"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir))
      if (e.is_regular_file() && e.path().extension() == ".urdf")
        seeds.push_back({fs::relative(e.path(), root).string(), InputKind::Urdf, readFile(e.path())});
  for (const auto& e : fs::directory_iterator(root / "models/examples"))
    if (e.is_regular_file() && (e.path().extension() == ".yaml" || e.path().extension() == ".yml")) {
      const std::string text = readFile(e.path());
      seeds.push_back({fs::relative(e.path(), root).string(), yamlKind(text), text});
    }
  // directory order is the file system's: sort, so that mutant i is the same everywhere
  std::sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) { return a.name < b.name; });
  return seeds;
}

// ---- what a crash or a hang leaves: the mutant and what made it, written from a signal handler
// (async-signal-safe: write, open, _exit) ----
char g_current_description[4096];
char g_current_finding_path[4096];
const char* g_current_data = nullptr;
std::size_t g_current_size = 0;

void writeAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = write(fd, p, n);
    if (w <= 0) return;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}
void say(const char* s) { writeAll(2, s, std::strlen(s)); }

void saveCurrent(const char* what) {
  say("\nFINDING (");
  say(what);
  say("): ");
  say(g_current_description);
  say("\n  mutant: ");
  say(g_current_finding_path);
  say("\n");
  const int fd = open(g_current_finding_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    writeAll(fd, g_current_data, g_current_size);
    close(fd);
  }
}

void onSignal(int sig) {
  saveCurrent(sig == SIGALRM   ? "hang: no outcome within --timeout"
              : sig == SIGSEGV ? "crash: SIGSEGV"
              : sig == SIGBUS  ? "crash: SIGBUS"
              : sig == SIGFPE  ? "crash: SIGFPE"
              : sig == SIGILL  ? "crash: SIGILL"
                               : "crash: SIGABRT");
  _exit(1);
}

#ifdef RNSIM_FUZZ_ASAN
void onSanitizerDeath() { saveCurrent("sanitizer report above"); }
#endif

void installCrashHandlers() {
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) signal(sig, onSignal);
#ifdef RNSIM_FUZZ_ASAN
  __sanitizer_set_death_callback(onSanitizerDeath);
#endif
}

void copyTree(const fs::path& from, const fs::path& to) {
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

struct Options {
  fs::path root = ".";
  fs::path findings = "fuzz-findings";
  double seconds = 0;
  long count = -1;
  long first = 0;  // the first mutant's index (--first N --count 1: mutant N alone)
  std::uint64_t seed = 1;
  unsigned timeout = 20;
  bool verbose = false;
  std::string replay, replay_kind;
};

int usage(const std::string& why) {
  std::cerr << "rnsim_fuzz_inputs: " << why
            << "\nusage: rnsim_fuzz_inputs --root SRC [--seconds S] [--count N] [--first N] [--seed N] "
               "[--findings DIR] [--timeout S] [--verbose]\n       rnsim_fuzz_inputs --replay FILE --kind urdf|compose|plan\n";
  return 2;
}

int replay(const Options& o) {
  const auto kind = rnsim::fuzz::kindFromName(o.replay_kind);
  if (!kind) return usage("--kind: expected urdf, compose or plan");
  const fs::path scratch = fs::temp_directory_path() / ("rnsim-fuzz-replay-" + std::to_string(getpid()));
  fs::create_directories(scratch);
  const rnsim::fuzz::Outcome out = rnsim::fuzz::judge(*kind, o.replay, scratch.string());
  fs::remove_all(scratch);
  const char* names[] = {"accepted", "refused", "FINDING"};
  std::cout << names[out.category] << (out.type.empty() ? "" : " " + out.type) << (out.message.empty() ? "" : ": " + out.message)
            << (out.problem.empty() ? "" : " [" + out.problem + "]") << "\n";
  return out.category == rnsim::fuzz::Outcome::Finding ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage(a + ": missing value");
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--root") o.root = value();
      else if (a == "--findings") o.findings = value();
      else if (a == "--seconds") o.seconds = std::stod(value());
      else if (a == "--count") o.count = std::stol(value());
      else if (a == "--first") o.first = std::stol(value());
      else if (a == "--seed") o.seed = std::stoull(value());
      else if (a == "--timeout") o.timeout = static_cast<unsigned>(std::stoul(value()));
      else if (a == "--replay") o.replay = value();
      else if (a == "--kind") o.replay_kind = value();
      else if (a == "--verbose") o.verbose = true;
      else return usage("unknown argument '" + a + "'");
    } catch (const std::exception&) {
      return usage(a + ": not a number");
    }
  }
  if (!o.replay.empty()) return replay(o);
  if (o.seconds <= 0 && o.count < 0) return usage("give --seconds or --count (or both)");

  const std::vector<Seed> seeds = loadSeeds(o.root);
  if (seeds.empty()) return usage("no seeds under " + o.root.string());
  std::vector<std::vector<std::size_t>> by_seed_kind;  // seed indices per kind present, in kind order
  for (InputKind k : {InputKind::Urdf, InputKind::Compose, InputKind::Plan}) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < seeds.size(); ++i)
      if (seeds[i].kind == k) idx.push_back(i);
    if (!idx.empty()) by_seed_kind.push_back(idx);
  }
  // a copy of models/ and tests/models/, so that relative paths in a mutant resolve as beside its
  // seed, and mutants never touch the source tree
  const fs::path work = fs::temp_directory_path() / ("rnsim-fuzz-" + std::to_string(getpid()));
  for (const char* dir : {"models", "tests/models"}) copyTree(o.root / dir, work / dir);
  const fs::path scratch = work / "scratch";
  fs::create_directories(scratch);
  fs::create_directories(o.findings);
  installCrashHandlers();

  std::map<std::string, long> refused;  // by error class
  std::map<std::string, long> by_kind;
  std::set<std::string> seen;  // findings by (kind, type, problem, message without digits)
  long accepted = 0, findings = 0, n = o.first;
  double slowest = 0;  // the longest judge of one mutant, s (against --timeout)
  long slowest_n = -1;
  const auto start = std::chrono::steady_clock::now();
  for (; o.count < 0 || n < o.first + o.count; ++n) {
    if (o.seconds > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= o.seconds)
      break;
    Rng r{o.seed * 0x100000001B3ull + static_cast<std::uint64_t>(n)};
    for (int k = 0; k < 4; ++k) r.next();
    // a kind first (URDFs outnumber the YAML seeds), then one of its seeds
    const std::vector<std::size_t>& of_kind = by_seed_kind[r.below(by_seed_kind.size())];
    const Seed& seed = seeds[r.pick(of_kind)];
    std::string text = seed.text;
    std::string description = "seed " + seed.name + ", mutant " + std::to_string(n) + " of --seed " +
                              std::to_string(o.seed) + ":";
    const std::size_t steps = r.chance(25) ? 2 + r.below(3) : 1;
    for (std::size_t k = 0; k < steps; ++k) {
      const auto& [name, mutate] = kMutations[r.below(kMutations.size())];
      description += std::string(k ? ";" : "") + " " + mutate(text, r, seed.kind);
    }
    // the mutant beside its seed's copy (URDFs in their own folder: the plans' models stay intact)
    const fs::path seed_path(seed.name);
    const fs::path mutant = seed.kind == InputKind::Urdf
                                ? work / "mutants" / seed_path.filename()
                                : work / seed_path.parent_path() / ("mutant-" + seed_path.filename().string());
    fs::create_directories(mutant.parent_path());
    writeFile(mutant, text);
    const std::string kind = rnsim::fuzz::kindName(seed.kind);
    const fs::path finding_path =
        o.findings / ("finding-" + std::to_string(o.seed) + "-" + std::to_string(n) + "-" + kind + "-" +
                      seed_path.filename().string());
    std::snprintf(g_current_description, sizeof g_current_description, "%s", description.c_str());
    std::snprintf(g_current_finding_path, sizeof g_current_finding_path, "%s", finding_path.c_str());
    g_current_data = text.data();
    g_current_size = text.size();
    if (o.verbose) std::cerr << description << "\n";

    alarm(o.timeout);
    const auto t0 = std::chrono::steady_clock::now();
    const rnsim::fuzz::Outcome out = rnsim::fuzz::judge(seed.kind, mutant.string(), scratch.string());
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    alarm(0);
    if (took > slowest) {
      slowest = took;
      slowest_n = n;
    }
    ++by_kind[kind];
    if (out.category == rnsim::fuzz::Outcome::Accepted) {
      ++accepted;
    } else if (out.category == rnsim::fuzz::Outcome::Refused) {
      ++refused[out.type];
    } else {
      ++findings;
      std::string signature = kind + "|" + out.type + "|" + out.problem + "|";
      for (char c : out.message.substr(0, 80))
        if (!std::isdigit(static_cast<unsigned char>(c))) signature += c;
      if (seen.insert(signature).second) {
        writeFile(finding_path, text);
        std::cerr << "FINDING (" << out.problem << "): " << description << "\n  " << out.type << ": "
                  << printable(out.message.substr(0, 300)) << "\n  mutant: " << finding_path.string()
                  << "\n  replay: rnsim_fuzz_inputs --replay " << finding_path.string() << " --kind " << kind << "\n";
      }
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove_all(work);
  std::cout << "rnsim_fuzz_inputs: --seed " << o.seed << ": " << n - o.first << " mutants of " << seeds.size()
            << " seeds in " << elapsed << " s (";
  for (const auto& [k, c] : by_kind) std::cout << k << " " << c << (k == by_kind.rbegin()->first ? "" : ", ");
  std::cout << "): " << accepted << " accepted, ";
  for (const auto& [t, c] : refused) std::cout << c << " " << t << ", ";
  std::cout << findings << " findings (" << seen.size() << " distinct); slowest: mutant " << slowest_n << ", "
            << slowest << " s\n";
  return findings > 0 ? 1 : 0;
}
