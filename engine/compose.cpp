#include "engine/compose.hpp"

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

#include "engine/error.hpp"
#include "engine/file_kind.hpp"
#include "engine/yaml_key.hpp"

namespace rnsim {
namespace {

// every digit of a double, so that the composed text reads back to the same number
std::string exact(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

std::string exact3(const Vec3& v) { return exact(v[0]) + " " + exact(v[1]) + " " + exact(v[2]); }

// an XML comment must not contain "--"
std::string commentText(std::string s) {
  for (std::size_t k; (k = s.find("--")) != std::string::npos;) s.replace(k, 2, "- -");
  return s;
}

// a copied <link> without its <visual> and <collision> (meshes named relative to another package)
tinyxml2::XMLElement* withoutGeometry(tinyxml2::XMLElement* e) {
  for (const char* geometry : {"visual", "collision"})
    while (tinyxml2::XMLElement* g = e->FirstChildElement(geometry)) e->DeleteChild(g);
  return e;
}

// one URDF file as the composition takes it: its links and joints, in file order, and its root
struct UrdfPart {
  std::string path;  // as opened (the YAML's directory prepended)
  tinyxml2::XMLDocument doc;
  std::vector<const tinyxml2::XMLElement*> elements;  // <link> and <joint>
  std::string root;
};

class Composer {
 public:
  explicit Composer(std::string yaml_path) : file_(std::move(yaml_path)) {
    dir_ = std::filesystem::path(file_).parent_path();
  }
  std::string run();

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ModelError(file_ + ": key '" + key + "': " + what);
  }

  // ---- the YAML side ----
  // a mapping whose keys are all in `allowed`; key is its own name ("" for the top level)
  void checkKeys(const YAML::Node& node, const std::string& key,
                 const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) {
      if (key.empty()) throw InputError(file_ + ": expected a mapping with keys base and arms");
      fail(key, "expected a mapping");
    }
    std::vector<std::string> seen;
    for (const auto& kv : node) {
      const std::string k = yamlKeyText(kv.first, file_);
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        throw InputError(file_ + ": unknown key '" + (key.empty() ? k : key + "." + k) + "'");
      // yaml-cpp keeps a key given twice and a lookup finds one of them: refused
      if (std::find(seen.begin(), seen.end(), k) != seen.end())
        throw InputError(file_ + ": key '" + (key.empty() ? k : key + "." + k) + "' is given twice");
      seen.push_back(k);
    }
  }
  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + node.Scalar() + "' is not a number");
    }
    if (!std::isfinite(v)) fail(key, "'" + node.Scalar() + "' is not a finite number");
    return v;
  }
  Vec3 vec3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence()) fail(key, "expected a list of 3 numbers, [x, y, z]");
    if (node.size() != 3)
      fail(key, "expected a list of 3 numbers, got " + std::to_string(node.size()));
    return Vec3(number(node[0], key), number(node[1], key), number(node[2], key));
  }
  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a string");
    return node.Scalar();
  }
  std::string name(const YAML::Node& node, const std::string& key) const {
    const std::string s = text(node, key);
    if (s.empty()) fail(key, "empty name");
    return s;
  }

  // ---- the URDF side ----
  void readPart(const std::string& relative, const std::string& key, UrdfPart& part) const;
  tinyxml2::XMLElement* baseBody(const YAML::Node& base);
  // records a link or joint name of the composed robot; two owners of one name are refused
  void claim(std::map<std::string, std::string>& names, const char* kind, const std::string& n,
             const std::string& owner, const std::string& key) const {
    const auto [it, inserted] = names.emplace(n, owner);
    if (inserted) return;
    if (it->second == owner) fail(key, std::string(kind) + " '" + n + "' is defined twice in " + owner);
    fail(key, std::string(kind) + " '" + n + "' of " + owner + " collides with " + kind + " '" + n +
                  "' of " + it->second);
  }

  std::string file_;
  std::filesystem::path dir_;
  tinyxml2::XMLDocument out_;
  tinyxml2::XMLElement* robot_ = nullptr;
  std::map<std::string, std::string> link_owner_, joint_owner_;  // name -> who defines it
};

void Composer::readPart(const std::string& relative, const std::string& key, UrdfPart& part) const {
  const std::filesystem::path p(relative);
  part.path = (p.is_absolute() || dir_.empty() ? p : dir_ / p).string();
  if (const std::string kind = notRegularFile(part.path); !kind.empty())
    throw IoError(file_ + ": key '" + key + "': " + part.path + ": is " + kind + ", not a regular file");
  std::ifstream in(part.path, std::ios::binary);
  if (!in) throw IoError(file_ + ": key '" + key + "': " + part.path + ": cannot open the model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string content = ss.str();
  const std::string where = part.path + ":";
  if (part.doc.Parse(content.c_str(), content.size()) != tinyxml2::XML_SUCCESS)
    fail(key, where + std::to_string(part.doc.ErrorLineNum()) + ": XML error: " + part.doc.ErrorStr());
  const tinyxml2::XMLElement* robot = part.doc.FirstChildElement("robot");
  if (!robot) fail(key, part.path + ": no <robot> element: not a URDF file");
  // only links and joints are taken: a xacro file would lose what its macros define without the
  // parser seeing them, so it is refused here (elements xacro:..., attributes with ${ or $()
  std::vector<const tinyxml2::XMLElement*> stack = {robot};
  while (!stack.empty()) {
    const tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    bool xacro = std::string(e->Name()).rfind("xacro:", 0) == 0;
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a && !xacro; a = a->Next()) {
      const std::string v = a->Value();
      xacro = v.find("${") != std::string::npos || v.find("$(") != std::string::npos;
    }
    if (xacro)
      fail(key, where + std::to_string(e->GetLineNum()) +
                    ": this is a xacro file: expand it with xacro first (xacro FILE.urdf.xacro > FILE.urdf)");
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
      stack.push_back(c);
  }
  std::vector<std::string> links, children;
  for (auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Name();
    if (kind == "link") {
      const char* n = e->Attribute("name");
      if (!n || !*n) fail(key, where + std::to_string(e->GetLineNum()) + ": <link> without a name");
      links.push_back(n);
    } else if (kind == "joint") {
      const tinyxml2::XMLElement* c = e->FirstChildElement("child");
      if (c && c->Attribute("link")) children.push_back(c->Attribute("link"));
    } else {
      continue;  // materials, transmissions, gazebo, ...: not part of the model
    }
    part.elements.push_back(e);
  }
  if (links.empty()) fail(key, part.path + ": robot has no <link>");
  std::vector<std::string> roots;
  for (const std::string& n : links)
    if (std::find(children.begin(), children.end(), n) == children.end()) roots.push_back(n);
  if (roots.size() != 1) {
    std::string names;
    for (std::size_t r = 0; r < roots.size() && r < 4; ++r) names += (r ? ", '" : "'") + roots[r] + "'";
    if (roots.size() > 4) names += ", ...";
    fail(key, part.path + ": " + (roots.empty() ? "no root link (the joints form a cycle)"
                                                 : std::to_string(roots.size()) + " root links (" +
                                                       names + "): it must be one tree"));
  }
  part.root = roots[0];
}

// the base body: a link with the given mass, centre of mass and inertia (or a solid box's)
tinyxml2::XMLElement* Composer::baseBody(const YAML::Node& base) {
  checkKeys(base, "base", {"name", "mass", "inertia", "box", "com"});
  const std::string link = base["name"] ? name(base["name"], "base.name") : "base";
  if (!base["mass"]) fail("base.mass", "required (kg)");
  const double mass = number(base["mass"], "base.mass");
  if (!(mass > 0.0)) fail("base.mass", "must be > 0 (kg), got " + numberText(mass));
  const Vec3 com = base["com"] ? vec3(base["com"], "base.com") : Vec3::Zero();
  if (base["inertia"] && base["box"]) fail("base", "give inertia or box, not both");
  if (!base["inertia"] && !base["box"])
    fail("base", "needs inertia (ixx, iyy, izz[, ixy, ixz, iyz]) or box ([x, y, z] m)");
  double I[6] = {0, 0, 0, 0, 0, 0};  // ixx, iyy, izz, ixy, ixz, iyz about the CoM, base axes
  Vec3 box = Vec3::Zero();
  if (base["inertia"]) {
    const YAML::Node in = base["inertia"];
    const char* names[6] = {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"};
    checkKeys(in, "base.inertia", {names, names + 6});
    for (int k = 0; k < 6; ++k) {
      const std::string key = std::string("base.inertia.") + names[k];
      if (in[names[k]]) I[k] = number(in[names[k]], key);
      else if (k < 3) fail(key, "required (kg m^2)");
    }
  } else {
    box = vec3(base["box"], "base.box");
    if (box.minCoeff() < 0.0) fail("base.box", "sizes must be >= 0 (m)");
    // solid box of uniform density about its centre
    I[0] = mass / 12.0 * (box[1] * box[1] + box[2] * box[2]);
    I[1] = mass / 12.0 * (box[0] * box[0] + box[2] * box[2]);
    I[2] = mass / 12.0 * (box[0] * box[0] + box[1] * box[1]);
  }
  tinyxml2::XMLElement* l = out_.NewElement("link");
  l->SetAttribute("name", link.c_str());
  tinyxml2::XMLElement* inertial = l->InsertNewChildElement("inertial");
  tinyxml2::XMLElement* o = inertial->InsertNewChildElement("origin");
  o->SetAttribute("xyz", exact3(com).c_str());
  o->SetAttribute("rpy", "0 0 0");
  inertial->InsertNewChildElement("mass")->SetAttribute("value", exact(mass).c_str());
  tinyxml2::XMLElement* ie = inertial->InsertNewChildElement("inertia");
  ie->SetAttribute("ixx", exact(I[0]).c_str());
  ie->SetAttribute("ixy", exact(I[3]).c_str());
  ie->SetAttribute("ixz", exact(I[4]).c_str());
  ie->SetAttribute("iyy", exact(I[1]).c_str());
  ie->SetAttribute("iyz", exact(I[5]).c_str());
  ie->SetAttribute("izz", exact(I[2]).c_str());
  if (base["box"])  // the size, for the reader (geometry is ignored when loading)
    l->InsertNewChildElement("visual")->InsertNewChildElement("geometry")->InsertNewChildElement("box")->SetAttribute(
        "size", exact3(box).c_str());
  return l;
}

std::string Composer::run() {
  YAML::Node root;
  requireRegularFile<IoError>(file_);
  try {
    root = YAML::LoadFile(file_);
  } catch (const YAML::BadFile&) {
    throw IoError(file_ + ": cannot read the composition file");
  } catch (const YAML::Exception& e) {
    throw InputError(file_ + ":" + std::to_string(e.mark.line + 1) + ": YAML error: " + e.msg);
  }
  checkKeys(root, "", {"name", "base", "arms"});
  const std::string robot_name =
      root["name"] ? name(root["name"], "name") : std::filesystem::path(file_).stem().string();
  if (!root["base"]) throw InputError(file_ + ": key 'base': required (a base body or a base urdf)");
  if (!root["arms"]) throw InputError(file_ + ": key 'arms': required (a list of arms)");
  const YAML::Node base = root["base"];
  const YAML::Node arms = root["arms"];
  if (!arms.IsSequence() || arms.size() == 0)
    fail("arms", "expected a list of arms [{urdf, mount, parent_link, prefix}, ...]");

  out_.InsertEndChild(out_.NewDeclaration());
  out_.InsertEndChild(out_.NewComment(
      commentText(" composed by rnsim from " + file_ + " (rnsim compose); geometry dropped ").c_str()));
  robot_ = out_.NewElement("robot");
  robot_->SetAttribute("name", robot_name.c_str());
  out_.InsertEndChild(robot_);

  // the base: a body, or a URDF copied as it is (without geometry)
  if (!base.IsMap()) fail("base", "expected a mapping: a base body {name, mass, inertia or box, com} or {urdf: FILE}");
  const bool body = base["mass"] || base["inertia"] || base["box"] || base["com"];
  if (!base["urdf"] && !body)
    fail("base", "neither a base body (mass with inertia or box) nor a base urdf");
  if (base["urdf"] && body) fail("base", "a base body (mass, inertia, box, com) or a base urdf, not both");
  std::string base_root;
  std::vector<std::string> base_links;
  UrdfPart base_part;
  if (base["urdf"]) {
    checkKeys(base, "base", {"urdf"});
    readPart(text(base["urdf"], "base.urdf"), "base.urdf", base_part);
    const std::string owner = "the base (" + base_part.path + ")";
    robot_->InsertEndChild(out_.NewComment(commentText(" base: " + base_part.path + " ").c_str()));
    for (const tinyxml2::XMLElement* e : base_part.elements) {
      tinyxml2::XMLElement* c = withoutGeometry(e->DeepClone(&out_)->ToElement());
      if (std::string(c->Name()) == "link") {
        claim(link_owner_, "link", c->Attribute("name"), owner, "base.urdf");
        base_links.push_back(c->Attribute("name"));
      } else if (const char* n = c->Attribute("name")) {
        claim(joint_owner_, "joint", n, owner, "base.urdf");
      }
      robot_->InsertEndChild(c);
    }
    base_root = base_part.root;
  } else {
    tinyxml2::XMLElement* l = baseBody(base);
    base_root = l->Attribute("name");
    base_links.push_back(base_root);
    claim(link_owner_, "link", base_root, "the base", "base.name");
    robot_->InsertEndChild(l);
  }

  for (std::size_t i = 0; i < arms.size(); ++i) {
    const std::string key = "arms[" + std::to_string(i) + "]";
    const YAML::Node arm = arms[i];
    checkKeys(arm, key, {"urdf", "mount", "parent_link", "prefix"});
    if (!arm["urdf"]) fail(key + ".urdf", "required (the arm's URDF file)");
    const std::string prefix = arm["prefix"] ? text(arm["prefix"], key + ".prefix") : "";
    std::string parent = base_root;
    if (arm["parent_link"]) {
      parent = name(arm["parent_link"], key + ".parent_link");
      if (std::find(base_links.begin(), base_links.end(), parent) == base_links.end()) {
        std::string known;
        for (std::size_t k = 0; k < base_links.size() && k < 6; ++k) known += (k ? ", " : "") + base_links[k];
        if (base_links.size() > 6) known += ", ...";
        fail(key + ".parent_link", "'" + parent + "' is not a link of the base (" + known + ")");
      }
    }
    Vec3 xyz = Vec3::Zero(), rpy = Vec3::Zero();
    std::string mount_joint = prefix + "mount_joint";
    if (const YAML::Node mount = arm["mount"]) {
      checkKeys(mount, key + ".mount", {"xyz", "rpy", "joint"});
      if (mount["xyz"]) xyz = vec3(mount["xyz"], key + ".mount.xyz");
      if (mount["rpy"]) rpy = vec3(mount["rpy"], key + ".mount.rpy");
      if (mount["joint"]) mount_joint = name(mount["joint"], key + ".mount.joint");
    }
    UrdfPart part;
    readPart(text(arm["urdf"], key + ".urdf"), key + ".urdf", part);
    const std::string owner = key + " (" + part.path + ")";
    robot_->InsertEndChild(out_.NewComment(
        commentText(" " + key + ": " + part.path + ", prefix '" + prefix + "', on '" + parent + "' ").c_str()));

    // the mount: a fixed joint from the parent link to the arm's root link (its name is claimed
    // after the arm's, so that two arms with one prefix are reported by their links)
    tinyxml2::XMLElement* j = out_.NewElement("joint");
    j->SetAttribute("name", mount_joint.c_str());
    j->SetAttribute("type", "fixed");
    tinyxml2::XMLElement* o = j->InsertNewChildElement("origin");
    o->SetAttribute("xyz", exact3(xyz).c_str());
    o->SetAttribute("rpy", exact3(rpy).c_str());
    j->InsertNewChildElement("parent")->SetAttribute("link", parent.c_str());
    j->InsertNewChildElement("child")->SetAttribute("link", (prefix + part.root).c_str());
    robot_->InsertEndChild(j);

    // the arm's links and joints, every name (and every reference to one) prefixed
    auto prefixed = [&](tinyxml2::XMLElement* e, const char* attr) {
      if (e && e->Attribute(attr)) e->SetAttribute(attr, (prefix + e->Attribute(attr)).c_str());
    };
    for (const tinyxml2::XMLElement* e : part.elements) {
      tinyxml2::XMLElement* c = withoutGeometry(e->DeepClone(&out_)->ToElement());
      prefixed(c, "name");
      if (std::string(c->Name()) == "link") {
        claim(link_owner_, "link", c->Attribute("name"), owner, key + ".prefix");
      } else {
        if (const char* n = c->Attribute("name")) claim(joint_owner_, "joint", n, owner, key + ".prefix");
        prefixed(c->FirstChildElement("parent"), "link");
        prefixed(c->FirstChildElement("child"), "link");
        prefixed(c->FirstChildElement("mimic"), "joint");
      }
      robot_->InsertEndChild(c);
    }
    claim(joint_owner_, "joint", mount_joint, key + " (its mount joint)", key + ".prefix");
  }
  tinyxml2::XMLPrinter printer;
  out_.Print(&printer);
  return printer.CStr();
}

}  // namespace

bool isCompositionFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".yaml" || ext == ".yml";
}

std::string composeUrdf(const std::string& yaml_path) { return Composer(yaml_path).run(); }

Model loadModelFile(const std::string& path, const UrdfOptions& options) {
  if (!isCompositionFile(path)) return parseUrdfFile(path, options);
  return parseUrdfString(composeUrdf(path), path, options);
}

}  // namespace rnsim
