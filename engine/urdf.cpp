#include "engine/urdf.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "engine/error.hpp"
#include "engine/file_kind.hpp"
#include "engine/utf8.hpp"

namespace rnsim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct UrdfLink {
  std::string name;
  int line = 0;
  double mass = 0.0;
  bool has_inertial = false;  // an <inertial> element was given
  Vec3 com = Vec3::Zero();    // link frame
  Mat3 inertia = Mat3::Zero();  // about the CoM, link axes
};

struct UrdfJoint {
  std::string name, type, parent, child;
  int line = 0;
  Pose origin;
  Vec3 axis = Vec3::UnitX();
  double lower = -kInf, upper = kInf, velocity = kInf, effort = kInf;
  std::string mimic;  // leader's name, "" when independent
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
  int mimic_line = 0;
  bool locked = false;
  double locked_value = 0.0;
};

class Parser {
 public:
  Parser(std::string source, const UrdfOptions& options)
      : source_(std::move(source)), options_(options) {}

  Model run(const std::string& text);

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    std::ostringstream os;
    os << source_;
    if (line > 0) os << ":" << line;
    os << ": " << what;
    throw ModelError(os.str());
  }
  void warn(int line, const std::string& what) {
    std::ostringstream os;
    os << source_;
    if (line > 0) os << ":" << line;
    os << ": " << what;
    model_.warnings.push_back(os.str());
  }

  // a whitespace-separated list of exactly n finite numbers (strtod over the attribute text: no
  // stream or string per number, since loading a 100,000-link chain parses millions of them)
  void numbers(const tinyxml2::XMLElement* e, const char* attr, const std::string& ctx, int n,
               double* out) const {
    const char* s = e->Attribute(attr);
    if (!s) s = "";
    int k = 0;
    for (;;) {
      while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') ++s;
      if (!*s) break;
      const char* tok_end = s;
      while (*tok_end && *tok_end != ' ' && *tok_end != '\t' && *tok_end != '\n' && *tok_end != '\r') ++tok_end;
      const std::string_view tok(s, static_cast<std::size_t>(tok_end - s));
      if (k == n) fail(e->GetLineNum(), ctx + " <" + e->Name() + " " + attr + ">: expected " +
                                           std::to_string(n) + " numbers, got more");
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end != tok_end)
        fail(e->GetLineNum(),
             ctx + " <" + e->Name() + " " + attr + ">: '" + std::string(tok) + "' is not a number");
      if (!std::isfinite(v))
        fail(e->GetLineNum(),
             ctx + " <" + e->Name() + " " + attr + ">: '" + std::string(tok) + "' is not a finite number");
      out[k++] = v;
      s = tok_end;
    }
    if (k != n)
      fail(e->GetLineNum(), ctx + " <" + e->Name() + " " + attr + ">: expected " +
                                std::to_string(n) + " numbers, got " + std::to_string(k));
  }
  // one optional number attribute; returns false when absent
  bool number(const tinyxml2::XMLElement* e, const char* attr, const std::string& ctx,
              double* out) const {
    if (!e->Attribute(attr)) return false;
    numbers(e, attr, ctx, 1, out);
    return true;
  }
  Pose origin(const tinyxml2::XMLElement* parent, const std::string& ctx) const {
    Pose X;
    const tinyxml2::XMLElement* o = parent->FirstChildElement("origin");
    if (!o) return X;
    double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
    if (o->Attribute("xyz")) numbers(o, "xyz", ctx, 3, xyz);
    if (o->Attribute("rpy")) numbers(o, "rpy", ctx, 3, rpy);
    X.p = Vec3(xyz[0], xyz[1], xyz[2]);
    X.R = rotationFromRpy(rpy[0], rpy[1], rpy[2]);
    return X;
  }

  UrdfLink readLink(const tinyxml2::XMLElement* e);
  UrdfJoint readJoint(const tinyxml2::XMLElement* e);
  void resolveMimicAndLocks(const std::map<std::string, int>& joint_index);
  void visit(int link, int body, const Pose& placement);

  std::string source_;
  UrdfOptions options_;
  Model model_;
  std::vector<UrdfLink> links_;
  std::vector<UrdfJoint> joints_;
  std::map<std::string, int> link_index_;
  std::vector<std::vector<int>> child_joints_;  // per link, joints in file order
  std::vector<std::string> mimic_names_;         // per model joint: its leader, "" if none
  // per body: accumulated mass, first moment and inertia about the body origin (body axes)
  std::vector<double> acc_m_;
  std::vector<Vec3> acc_h_;
  std::vector<Mat3> acc_I_;
};

UrdfLink Parser::readLink(const tinyxml2::XMLElement* e) {
  UrdfLink L;
  L.line = e->GetLineNum();
  const char* name = e->Attribute("name");
  if (!name || !*name) fail(L.line, "<link> without a name");
  L.name = name;
  const std::string ctx = "link '" + L.name + "'";
  const tinyxml2::XMLElement* in = e->FirstChildElement("inertial");
  if (!in) return L;
  L.has_inertial = true;
  const Pose X = origin(in, ctx + " <inertial>");
  const tinyxml2::XMLElement* me = in->FirstChildElement("mass");
  if (me && !number(me, "value", ctx, &L.mass)) fail(me->GetLineNum(), ctx + " <mass> has no value");
  if (L.mass < 0.0) fail(me->GetLineNum(), ctx + ": negative mass " + numberText(L.mass));
  Mat3 I = Mat3::Zero();
  if (const tinyxml2::XMLElement* ie = in->FirstChildElement("inertia")) {
    const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    double v[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 6; ++k)
      if (!number(ie, names[k], ctx, &v[k]))
        warn(ie->GetLineNum(), ctx + " <inertia> lacks " + names[k] + ": taken as 0");
    I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
    // physical checks on the principal moments
    Eigen::SelfAdjointEigenSolver<Mat3> es(I);
    const Vec3 lam = es.eigenvalues();
    const double scale = std::max(std::abs(lam.maxCoeff()), 1e-300);
    const double tol = inertiaTolerance(lam);
    if (lam.minCoeff() < -tol)
      fail(ie->GetLineNum(), ctx + ": inertia is not positive semi-definite (principal moments " +
                                 numberText(lam[0]) + ", " + numberText(lam[1]) + ", " +
                                 numberText(lam[2]) + " kg m^2; tolerance " + numberText(tol) + ")");
    if (lam[0] + lam[1] < lam[2] * (1.0 - 1e-9) - tol && lam[2] > tol)
      warn(ie->GetLineNum(), ctx + ": principal moments violate the triangle inequality (" +
                                 numberText(lam[0]) + " + " + numberText(lam[1]) +
                                 " < " + numberText(lam[2]) + "): kept as given");
    if (L.mass == 0.0 && scale > 0.0 && lam.maxCoeff() > 0.0)
      warn(ie->GetLineNum(), ctx + ": zero mass but nonzero inertia: kept (rotational inertia only)");
  } else if (L.mass > 0.0) {
    // urdfdom refuses an <inertial> without <inertia>; a point mass is what the values say
    warn(in->GetLineNum(), ctx + ": <inertial> has a <mass> but no <inertia>: taken as a point mass at its origin");
  }
  L.com = X.p;
  L.inertia = X.R * I * X.R.transpose();
  return L;
}

UrdfJoint Parser::readJoint(const tinyxml2::XMLElement* e) {
  UrdfJoint J;
  J.line = e->GetLineNum();
  const char* name = e->Attribute("name");
  if (!name || !*name) fail(J.line, "<joint> without a name");
  J.name = name;
  const std::string ctx = "joint '" + J.name + "'";
  const char* type = e->Attribute("type");
  if (!type) fail(J.line, ctx + " has no type");
  J.type = type;
  if (J.type == "floating" || J.type == "planar")
    fail(J.line, ctx + ": joint type '" + J.type +
                     "' is not supported (the root link is the free-floating base; arms take "
                     "revolute, continuous, prismatic and fixed joints)");
  if (J.type != "revolute" && J.type != "continuous" && J.type != "prismatic" && J.type != "fixed")
    fail(J.line, ctx + ": unknown joint type '" + J.type + "'");
  const tinyxml2::XMLElement* pe = e->FirstChildElement("parent");
  const tinyxml2::XMLElement* ce = e->FirstChildElement("child");
  if (!pe || !pe->Attribute("link")) fail(J.line, ctx + " has no <parent link>");
  if (!ce || !ce->Attribute("link")) fail(J.line, ctx + " has no <child link>");
  J.parent = pe->Attribute("link");
  J.child = ce->Attribute("link");
  J.origin = origin(e, ctx);
  if (J.type == "fixed") return J;
  if (const tinyxml2::XMLElement* ae = e->FirstChildElement("axis")) {
    double a[3];
    numbers(ae, "xyz", ctx, 3, a);
    J.axis = Vec3(a[0], a[1], a[2]);
    const double n = J.axis.norm();
    if (n == 0.0) fail(ae->GetLineNum(), ctx + ": zero axis");
    if (std::abs(n - 1.0) > 1e-6)
      warn(ae->GetLineNum(), ctx + ": axis of length " + numberText(n) + " normalised");
    J.axis /= n;
  }
  if (const tinyxml2::XMLElement* me = e->FirstChildElement("mimic")) {
    const char* leader = me->Attribute("joint");
    if (!leader || !*leader) fail(me->GetLineNum(), ctx + " <mimic> has no joint");
    J.mimic = leader;
    J.mimic_line = me->GetLineNum();
    number(me, "multiplier", ctx + " <mimic>", &J.mimic_multiplier);
    number(me, "offset", ctx + " <mimic>", &J.mimic_offset);
  }
  const tinyxml2::XMLElement* le = e->FirstChildElement("limit");
  // velocity and effort; a value <= 0 is a mistake or some exporters' "no limit": no limit, said
  auto rates = [&] {
    number(le, "velocity", ctx, &J.velocity);
    number(le, "effort", ctx, &J.effort);
    if (J.velocity <= 0.0)
      warn(le->GetLineNum(), ctx + ": <limit velocity=\"" + numberText(J.velocity) + "\">: not positive, treated as no velocity limit");
    if (J.effort <= 0.0)
      warn(le->GetLineNum(), ctx + ": <limit effort=\"" + numberText(J.effort) + "\">: not positive, treated as no effort limit");
  };
  if (J.type == "continuous") {
    if (le) rates();
    return J;
  }
  if (!le) {
    warn(J.line, ctx + ": " + J.type + " joint without <limit>: treated as unlimited");
    return J;
  }
  const bool has_lo = number(le, "lower", ctx, &J.lower);
  const bool has_hi = number(le, "upper", ctx, &J.upper);
  rates();
  if (!has_lo || !has_hi) {
    warn(le->GetLineNum(), ctx + ": <limit> without lower/upper: position treated as unlimited");
    if (!has_lo) J.lower = -kInf;
    if (!has_hi) J.upper = kInf;
  }
  if (J.lower > J.upper)
    fail(le->GetLineNum(), ctx + ": lower limit " + numberText(J.lower) +
                               " is above upper limit " + numberText(J.upper));
  return J;
}

// mimic chains resolved to independent leaders; locked joints (and the followers of a locked
// leader) become fixed joints at their value, so visit() merges them like any fixed joint
void Parser::resolveMimicAndLocks(const std::map<std::string, int>& joint_index) {
  for (UrdfJoint& J : joints_) {
    if (J.mimic.empty()) continue;
    const std::string ctx = "joint '" + J.name + "' <mimic joint='" + J.mimic + "'>";
    const auto it = joint_index.find(J.mimic);
    if (it == joint_index.end()) fail(J.mimic_line, ctx + ": no such joint");
    if (J.mimic == J.name) fail(J.mimic_line, ctx + ": a joint cannot mimic itself");
    if (joints_[it->second].type == "fixed") fail(J.mimic_line, ctx + ": the leader is a fixed joint");
  }
  // follow chains (a follower of a follower) to the independent leader, composing the relations
  for (UrdfJoint& J : joints_) {
    int hops = 0;
    while (!J.mimic.empty()) {
      const UrdfJoint& L = joints_[joint_index.at(J.mimic)];
      if (L.mimic.empty()) break;
      if (++hops > static_cast<int>(joints_.size()))
        fail(J.mimic_line, "joint '" + J.name + "': <mimic> relations form a cycle");
      J.mimic_offset += J.mimic_multiplier * L.mimic_offset;
      J.mimic_multiplier *= L.mimic_multiplier;
      J.mimic = L.mimic;
    }
  }
  for (const auto& [name, value] : options_.locked) {
    const std::string ctx = "locked joint '" + name + "'";
    const auto it = joint_index.find(name);
    if (it == joint_index.end()) fail(0, ctx + ": no such joint");
    UrdfJoint& J = joints_[it->second];
    if (J.type == "fixed") fail(J.line, ctx + ": it is a fixed joint already");
    if (!J.mimic.empty()) {
      // a follower locks with its leader; naming it too is fine where the values agree (files
      // record both, and simulate passes them back)
      const auto leader = options_.locked.find(J.mimic);
      const double want = leader == options_.locked.end() ? 0.0 : J.mimic_multiplier * leader->second + J.mimic_offset;
      if (leader != options_.locked.end() && std::abs(value - want) <= 1e-12 * std::max(1.0, std::abs(want))) continue;
      fail(J.line, ctx + ": it mimics '" + J.mimic + "' (q = " + numberText(J.mimic_multiplier) + " q_" +
                       J.mimic + " + " + numberText(J.mimic_offset) + "): lock '" + J.mimic + "' instead");
    }
    if (!std::isfinite(value)) fail(J.line, ctx + ": value " + numberText(value) + " is not a finite number");
    if (value < J.lower || value > J.upper)
      fail(J.line, ctx + ": value " + numberText(value) + " is outside its limits [" +
                       numberText(J.lower) + ", " + numberText(J.upper) + "]");
    J.locked = true;
    J.locked_value = value;
  }
  // followers of a locked leader are locked with it
  for (UrdfJoint& J : joints_)
    if (!J.mimic.empty()) {
      const UrdfJoint& L = joints_[joint_index.at(J.mimic)];
      if (!L.locked) continue;
      J.locked = true;
      J.locked_value = J.mimic_multiplier * L.locked_value + J.mimic_offset;
      if (J.locked_value < J.lower || J.locked_value > J.upper)
        fail(J.line, "joint '" + J.name + "' follows locked '" + L.name + "' to " +
                         numberText(J.locked_value) + ", outside its limits [" + numberText(J.lower) +
                         ", " + numberText(J.upper) + "]");
    }
  for (UrdfJoint& J : joints_) {
    if (!J.locked) continue;
    Pose motion;
    if (J.type == "prismatic")
      motion.p = J.axis * J.locked_value;
    else
      motion.R = Eigen::AngleAxisd(J.locked_value, J.axis).toRotationMatrix();
    J.origin = J.origin * motion;
    J.type = "fixed";
    J.mimic.clear();
    model_.locked.emplace_back(J.name, J.locked_value);
  }
}

void Parser::visit(int root, int root_body, const Pose& root_placement) {
  // depth first in file order without recursion (a chain of 100,000 links would overflow the
  // stack): each item is a link to visit, reached from its parent body through a joint (-1 for
  // the root); a moving joint's body is created when its item is taken, so bodies are numbered
  // in the same preorder as a recursive walk
  struct Item {
    int link, body, joint;
    Pose placement;  // of the joint's parent frame (of the link, for the root) in the body
  };
  std::vector<Item> stack = {{root, root_body, -1, root_placement}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    int body = it.body;
    Pose placement = it.placement;
    if (it.joint >= 0) {
      const UrdfJoint& J = joints_[it.joint];
      if (J.type == "fixed") {
        placement = placement * J.origin;
      } else {
        // a link that starts a moving body but has no <inertial> is massless: say so (a frame
        // hung on a fixed joint, e.g. a tool frame, is massless by intent and not reported)
        if (!links_[it.link].has_inertial)
          warn(links_[it.link].line, "link '" + J.child + "' has no <inertial>: taken as massless");
        body = model_.nb++;
        model_.parent.push_back(it.body);
        model_.body_names.push_back(J.child);
        model_.joint_names.push_back(J.name);
        model_.joint_type.push_back(J.type == "prismatic"    ? JointType::Prismatic
                                    : J.type == "continuous" ? JointType::Continuous
                                                             : JointType::Revolute);
        model_.joint_placement.push_back(placement * J.origin);
        model_.joint_axis.push_back(J.axis);
        model_.lower.push_back(J.lower);
        model_.upper.push_back(J.upper);
        model_.velocity_limit.push_back(J.velocity);
        model_.effort_limit.push_back(J.effort);
        mimic_names_.push_back(J.mimic);
        model_.mimic_multiplier.push_back(J.mimic.empty() ? 1.0 : J.mimic_multiplier);
        model_.mimic_offset.push_back(J.mimic.empty() ? 0.0 : J.mimic_offset);
        acc_m_.push_back(0.0);
        acc_h_.push_back(Vec3::Zero());
        acc_I_.push_back(Mat3::Zero());
        placement = Pose{};
      }
    }
    const int l = it.link;
    const UrdfLink& L = links_[l];
    model_.frames.push_back(Frame{L.name, body, placement});
    const int frame = static_cast<int>(model_.frames.size()) - 1;
    // merge this link's inertia into its body (exact: parallel axis about the body origin)
    const Vec3 c = placement.act(L.com);
    acc_m_[body] += L.mass;
    acc_h_[body] += L.mass * c;
    acc_I_[body] += placement.R * L.inertia * placement.R.transpose() + parallelAxis(L.mass, c);
    if (child_joints_[l].empty() && body != 0) model_.end_effectors.push_back(frame);
    // children in reverse, so that the first is taken first
    for (auto jj = child_joints_[l].rbegin(); jj != child_joints_[l].rend(); ++jj)
      stack.push_back({link_index_.at(joints_[*jj].child), body, *jj, placement});
  }
}

// Where text is not valid UTF-8 (overlong forms, surrogates and code points beyond U+10FFFF
// included) or holds a NUL byte: 1-based line and column (characters before it + 1) and what,
// e.g. "not valid UTF-8 (byte 0xE9 at column 17)"; line 0 when the text is fine. Names in a URDF
// end up in HDF5 files, whose strings are UTF-8: a Latin-1 'café' must be refused here, not
// after a whole plan when the file is written.
std::pair<int, std::string> textProblem(const std::string& text) {
  const Utf8Problem bad = utf8Problem(text);
  if (!bad) return {0, {}};
  // its line, and its column in characters (lead bytes) since the line began
  int line = 1;
  long column = 1;
  for (std::size_t i = 0; i < bad.at; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++column;
    }
  }
  if (bad.nul) return {line, "contains a NUL byte (at column " + std::to_string(column) + ")"};
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(text[bad.at]));
  return {line, std::string("not valid UTF-8 (byte ") + hex + " at column " + std::to_string(column) + ")"};
}

Model Parser::run(const std::string& text) {
  if (const auto [line, problem] = textProblem(text); line > 0) fail(line, problem);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    fail(doc.ErrorLineNum(), std::string("XML error: ") + doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) fail(0, "no <robot> element: not a URDF file");
  // xacro macros, properties and arguments would be ignored and parts of the robot vanish: any
  // element named xacro:... or attribute holding ${...} or $(...) (the parsed tree, so comments
  // do not count), walked without recursion
  std::vector<const tinyxml2::XMLElement*> stack = {robot};
  while (!stack.empty()) {
    const tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    const char* name = e->Name();
    if (std::strncmp(name, "xacro:", 6) == 0)
      fail(e->GetLineNum(), std::string("this is a xacro file ('<") + name + ">'): expand it with xacro first "
                            "(xacro FILE.urdf.xacro > FILE.urdf)");
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      const char* v = a->Value();
      if (std::strstr(v, "${") || std::strstr(v, "$("))
        fail(e->GetLineNum(), std::string("this is a xacro file ('") + v + "'): expand it with xacro first "
                              "(xacro FILE.urdf.xacro > FILE.urdf)");
    }
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) stack.push_back(c);
  }
  model_.name = robot->Attribute("name") ? robot->Attribute("name") : "";
  model_.source = source_;
  model_.urdf_text = text;

  // links and joints, with duplicate and reference checks
  for (auto* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    UrdfLink L = readLink(e);
    if (link_index_.count(L.name))
      fail(L.line, "link '" + L.name + "' is defined twice (first at line " +
                       std::to_string(links_[link_index_[L.name]].line) + ")");
    link_index_[L.name] = static_cast<int>(links_.size());
    links_.push_back(L);
  }
  if (links_.empty()) fail(robot->GetLineNum(), "robot has no <link>");
  child_joints_.assign(links_.size(), {});
  std::map<std::string, int> joint_index;
  std::vector<int> parent_joint(links_.size(), -1);
  for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    UrdfJoint J = readJoint(e);
    const std::string ctx = "joint '" + J.name + "'";
    if (joint_index.count(J.name))
      fail(J.line, ctx + " is defined twice (first at line " +
                       std::to_string(joints_[joint_index[J.name]].line) + ")");
    if (!link_index_.count(J.parent)) fail(J.line, ctx + ": parent link '" + J.parent + "' is not defined");
    if (!link_index_.count(J.child)) fail(J.line, ctx + ": child link '" + J.child + "' is not defined");
    if (J.parent == J.child) fail(J.line, ctx + ": link '" + J.child + "' is its own parent");
    const int c = link_index_[J.child];
    if (parent_joint[c] >= 0)
      fail(J.line, "link '" + J.child + "' is the child of two joints, '" +
                       joints_[parent_joint[c]].name + "' and '" + J.name +
                       "' (kinematic loops are not supported)");
    const int jj = static_cast<int>(joints_.size());
    joint_index[J.name] = jj;
    parent_joint[c] = jj;
    child_joints_[link_index_[J.parent]].push_back(jj);
    joints_.push_back(J);
  }
  resolveMimicAndLocks(joint_index);
  // exactly one root
  std::vector<int> roots;
  for (std::size_t l = 0; l < links_.size(); ++l)
    if (parent_joint[l] < 0) roots.push_back(static_cast<int>(l));
  if (roots.empty()) fail(robot->GetLineNum(), "the joints form a cycle: no link is a root");
  if (roots.size() > 1) {
    std::string names;
    for (std::size_t r = 0; r < roots.size() && r < 4; ++r)
      names += (r ? ", '" : "'") + links_[roots[r]].name + "'";
    if (roots.size() > 4) names += ", ...";
    fail(links_[roots[1]].line, std::to_string(roots.size()) + " root links (" + names +
                                    "): the robot must be one tree with the base as its root");
  }

  // depth-first walk from the base, merging fixed joints
  model_.nb = 1;
  model_.parent = {-1};
  model_.body_names = {links_[roots[0]].name};
  acc_m_ = {0.0};
  acc_h_ = {Vec3::Zero()};
  acc_I_ = {Mat3::Zero()};
  visit(roots[0], 0, Pose{});
  if (static_cast<int>(model_.frames.size()) != static_cast<int>(links_.size())) {
    // a link not reached from the root sits on a cycle
    std::vector<bool> seen(links_.size(), false);
    for (const Frame& f : model_.frames) seen[link_index_[f.name]] = true;
    for (std::size_t l = 0; l < links_.size(); ++l)
      if (!seen[l])
        fail(links_[l].line, "link '" + links_[l].name + "' lies on a cycle of joints");
  }
  // accumulated inertia -> mass, CoM and inertia about the CoM
  for (int b = 0; b < model_.nb; ++b) {
    const double m = acc_m_[b];
    const Vec3 c = m > 0.0 ? Vec3(acc_h_[b] / m) : Vec3::Zero();
    model_.mass.push_back(m);
    model_.com.push_back(c);
    model_.inertia.push_back(acc_I_[b] - parallelAxis(m, c));
  }
  model_.mimic_leader.assign(model_.njoints = model_.nb - 1, -1);
  for (int j = 0; j < model_.njoints; ++j)
    if (!mimic_names_[j].empty()) model_.mimic_leader[j] = model_.jointIndex(mimic_names_[j]);
  finalizeModel(model_);
  // joints that move nothing cannot be driven by torques
  for (const int j : jointsMovingNoInertia(model_))
    warn(0, "joint '" + model_.joint_names[j] +
                "' moves no mass or inertia (its joint-space inertia is zero): plans work, but "
                "`rnsim simulate` refuses the model (its mass matrix is singular)");
  return model_;
}

}  // namespace

Model parseUrdfString(const std::string& text, const std::string& source, const UrdfOptions& options) {
  return Parser(source, options).run(text);
}

Model parseUrdfFile(const std::string& path, const UrdfOptions& options) {
  requireRegularFile<ModelError>(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open the model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ModelError(path + ": cannot read the model file");
  return parseUrdfString(ss.str(), path, options);
}

}  // namespace rnsim
