// rnsim._rnsim: the Python extension over the libraries the CLI is built from (docs/python.md).
// Nothing here re-implements the CLI: options go through the option tables (planning/options.hpp,
// applyOptions: the same parsing, ranges and messages), inspect through inspectModel, summaries
// through experiments/summary.hpp, files through the CLI's writers and readers. The package
// python/rnsim/__init__.py wraps these handles in the documented API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/compose.hpp"
#include "engine/error.hpp"
#include "engine/urdf.hpp"
#include "experiments/cli_util.hpp"
#include "experiments/inspect.hpp"
#include "experiments/plan_config.hpp"
#include "experiments/plan_output.hpp"
#include "experiments/simulate.hpp"
#include "experiments/summary.hpp"
#include "planning/options.hpp"
#include "planning/planner.hpp"
#include "planning/simulation.hpp"

namespace py = pybind11;
using namespace rnsim;

namespace {

// ---- values ----

// float64's descriptor, made once; a new reference (PyArray_NewFromDescr and PyArray_FromAny
// steal one). Inspect's arrays are made straight through NumPy's C API: py::array's constructor
// costs about 1 us more, and inspect returns about twenty arrays
PyObject* doubleDescr() {
  static PyObject* const descr = py::detail::npy_api::get().PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_);
  Py_INCREF(descr);
  return descr;
}

py::array_t<double> toVector(const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}
// rows of equal length stacked: (S, n)
py::array_t<double> stack(const std::vector<VecX>& rows, Eigen::Index first = 0, Eigen::Index count = -1) {
  const Eigen::Index n = count >= 0 ? count : (rows.empty() ? 0 : rows.front().size() - first);
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(n)});
  double* p = out.mutable_data();
  for (const VecX& r : rows) {
    Eigen::Map<VecX>(p, n) = r.segment(first, n);
    p += n;
  }
  return out;
}

py::object fromJson(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(fromJson(e));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = fromJson(v);
      return std::move(d);
    }
    default: return py::none();
  }
}

// a keyword argument's value as the option table reads text: bool true/false, an integer, a
// float in the fewest digits that read back to the same double, a string as it is, a sequence
// (list, tuple, numpy array) comma-joined, a mapping {name: value} as "name=value;..." (the
// text form of arms, ee_goal)
std::string optionText(const py::handle& v, const std::string& where);

// the text of a 1-D float64 array or of a list or tuple of floats, the numbers' texts
// comma-joined as optionText joins them item by item (each item there is a float, np.float64
// included), read straight from the doubles: no Python object per number (q0 and qf of a plan:
// bench/README.md, "Python binding"); false for anything else
bool floatListText(const py::handle& v, std::string& out) {
  const auto add = [&out](std::size_t i, double x) {
    if (i > 0) out += ',';
    out += exactNumberText(x);
  };
  if (PyList_CheckExact(v.ptr()) || PyTuple_CheckExact(v.ptr())) {
    const Py_ssize_t size = PySequence_Fast_GET_SIZE(v.ptr());
    PyObject** items = PySequence_Fast_ITEMS(v.ptr());
    for (Py_ssize_t i = 0; i < size; ++i)
      if (!PyFloat_CheckExact(items[i])) return false;
    for (Py_ssize_t i = 0; i < size; ++i) add(static_cast<std::size_t>(i), PyFloat_AS_DOUBLE(items[i]));
    return true;
  }
  if (!py::isinstance<py::array_t<double, 0>>(v)) return false;  // float64 in this machine's byte order
  const auto* a = py::detail::array_proxy(v.ptr());
  if (a->nd != 1) return false;
  for (Py_intptr_t i = 0; i < a->dimensions[0]; ++i) {
    double x;
    std::memcpy(&x, a->data + i * a->strides[0], sizeof x);
    add(static_cast<std::size_t>(i), x);
  }
  return true;
}

std::string optionText(const py::handle& v, const std::string& where) {
  if (std::string list; floatListText(v, list)) return list;
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::dict>(v)) {
    std::string out;
    for (const auto& [k, item] : v.cast<py::dict>())
      out += (out.empty() ? "" : ";") + py::str(k).cast<std::string>() + "=" + optionText(item, where);
    return out;
  }
  if (py::isinstance<py::float_>(v)) return exactNumberText(v.cast<double>());
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::hasattr(v, "__iter__")) {
    std::string out;
    bool first = true;
    for (const py::handle item : py::iter(v)) {
      out += (first ? "" : ",") + optionText(item, where);
      first = false;
    }
    return out;
  }
  if (py::hasattr(v, "__index__")) return py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  if (py::hasattr(v, "__float__")) return exactNumberText(py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>());
  throw InputError(where + ": a " + py::str(py::type::of(v).attr("__name__")).cast<std::string>() +
                   " is not a value of this option (numbers, bool, str, a list of numbers, a dict)");
}

// the keyword options of a call, checked against the table: an unknown name is refused with the
// closest known one ("rnsim.plan: unknown option 'max_segment'; did you mean 'max_segments'?")
template <class Config>
GivenValues givenValues(const std::vector<OptionSpec<Config>>& table, const py::dict& options, const char* call) {
  GivenValues given;
  for (const auto& [k, v] : options) {
    const std::string name = py::str(k).cast<std::string>();
    if (!findOption(table, name)) {
      std::vector<std::string> names;
      for (const auto& o : table) names.push_back(o.name);
      const std::string close = cli::closestName(name, names);
      throw InputError(std::string(call) + ": unknown option '" + name + "'" +
                       (close.empty() ? "" : "; did you mean '" + close + "'?"));
    }
    if (v.is_none()) continue;  // not given: the table's default
    const std::string text = optionText(v, name);
    if (text.empty()) throw InputError(name + ": empty value");
    given[name] = {text, name};
  }
  return given;
}

// ---- warnings: what the CLI prints on stderr as "warning: ...", issued as rnsim.RnsimWarning ----

PyObject* rnsimWarning() {
  static PyObject* const category = PyErr_NewException("rnsim.RnsimWarning", PyExc_UserWarning, nullptr);
  return category;
}
// stacklevel 1: the caller of the binding's function (model.inspect); 2: of the package's
// wrapper around it (rnsim.plan). An error raised by a filter ("error") propagates.
void warn(const std::vector<std::string>& lines, int stacklevel) {
  for (const std::string& w : lines)
    if (PyErr_WarnEx(rnsimWarning(), w.c_str(), stacklevel) < 0) throw py::error_already_set();
}

// ---- handles ----

struct InspectNames;

struct PyModel {
  Model model;
  std::string path;  ///< as given to from_urdf ("" from a string): the plan file's /config/model
  std::map<std::string, double> locked;
  std::unique_ptr<InspectNames> inspect_names;  ///< what inspect's results share, made at its first call
};
using ModelPtr = std::shared_ptr<PyModel>;

// a tuple of strings (immutable: inspect hands the same tuple out every call)
py::tuple names(const std::vector<std::string>& v) {
  py::tuple t(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) t[i] = py::str(v[i]);
  return t;
}

// What every inspect result of a model shares, made at its first inspect: the names (the same
// str and tuple objects every call) and where each array goes in a result's buffer.
// The arrays, by slot: q, center_of_mass, H_b, H_bm, H_m, Ht_b, Ht_bm (kTop of them), then per
// arm Ht_bm and its singular values, then per end effector position, quaternion, jacobian and
// generalized_jacobian.
constexpr int kTop = 7, kPerArm = 2, kPerEndEffector = 4;
struct InspectNames {
  struct Arm {
    py::str name;
    py::tuple joints, end_effectors;
  };
  std::vector<Arm> arms;
  std::vector<py::str> end_effectors;
  std::vector<Eigen::Index> offset;  ///< per slot, in doubles; offset.back(): the buffer's size
};

InspectNames inspectNames(const InspectData& d) {
  InspectNames n;
  for (const InspectArm& a : d.arms) n.arms.push_back({py::str(a.name), names(a.joints), names(a.end_effectors)});
  for (const InspectEndEffector& e : d.end_effectors) n.end_effectors.push_back(py::str(e.name));
  Eigen::Index at = 0;
  const auto add = [&](Eigen::Index size) {
    n.offset.push_back(at);
    at += size;
  };
  for (const Eigen::Index s : {d.q.size(), d.center_of_mass.size(), d.H_b.size(), d.H_bm.size(), d.H_m.size(),
                               d.Ht_b.size(), d.Ht_bm.size()})
    add(s);
  for (const InspectArm& a : d.arms) {
    add(a.Ht_bm.size());
    add(a.singular_values.size());
  }
  for (const InspectEndEffector& e : d.end_effectors) {
    add(3);
    add(4);
    add(e.jacobian.size());
    add(e.generalized_jacobian.size());
  }
  n.offset.push_back(at);
  return n;
}

// One model.inspect(q): the InspectData as computed, and its arrays made when first read. An
// array is a C-order float64 view of the result's one malloc'd buffer (its values copied there
// in row-major order at that first read), owned by a capsule that every view holds as its base:
// a view outlives the result, and nothing refers back to the result (no cycle). A read array is
// cached, so m.H_b is m.H_b.
struct PyInspection {
  ModelPtr model;
  InspectData data;
  double* buffer = nullptr;
  py::object base;                  ///< the capsule that frees the buffer when the last view is gone
  std::vector<py::object> arrays;   ///< per slot (empty until the first array is read)

  const InspectNames& names() const { return *model->inspect_names; }

  // slot's values: column-major (Eigen's order), rows x cols; cols 0: a vector
  struct Source {
    const double* data;
    Eigen::Index rows, cols;
  };
  Source source(int slot) const {
    const auto mat = [](const MatX& m) { return Source{m.data(), m.rows(), m.cols()}; };
    switch (slot) {
      case 0: return {data.q.data(), data.q.size(), 0};
      case 1: return {data.center_of_mass.data(), 3, 0};
      case 2: return mat(data.H_b);
      case 3: return mat(data.H_bm);
      case 4: return mat(data.H_m);
      case 5: return mat(data.Ht_b);
      case 6: return mat(data.Ht_bm);
      default: break;
    }
    int s = slot - kTop;
    const int arm_slots = kPerArm * static_cast<int>(data.arms.size());
    if (s < arm_slots) {
      const InspectArm& a = data.arms[static_cast<std::size_t>(s / kPerArm)];
      return s % kPerArm == 0 ? mat(a.Ht_bm) : Source{a.singular_values.data(), a.singular_values.size(), 0};
    }
    s -= arm_slots;
    const InspectEndEffector& e = data.end_effectors[static_cast<std::size_t>(s / kPerEndEffector)];
    switch (s % kPerEndEffector) {
      case 0: return {e.position.data(), 3, 0};
      case 1: return {e.quaternion.data(), 4, 0};
      case 2: return mat(e.jacobian);
      default: return mat(e.generalized_jacobian);
    }
  }

  py::object array(int slot) {
    const std::vector<Eigen::Index>& offset = names().offset;
    if (arrays.empty()) {
      const std::size_t total = static_cast<std::size_t>(std::max<Eigen::Index>(offset.back(), 1));
      buffer = static_cast<double*>(std::malloc(sizeof(double) * total));
      if (!buffer) throw std::bad_alloc();
      base = py::reinterpret_steal<py::object>(
          PyCapsule_New(buffer, nullptr, [](PyObject* c) { std::free(PyCapsule_GetPointer(c, nullptr)); }));
      if (!base) {
        std::free(buffer);
        throw py::error_already_set();
      }
      arrays.resize(offset.size() - 1);
    }
    py::object& out = arrays[static_cast<std::size_t>(slot)];
    if (out) return out;
    const Source s = source(slot);
    double* p = buffer + offset[static_cast<std::size_t>(slot)];
    const int nd = s.cols == 0 ? 1 : 2;
    const Py_intptr_t dims[2] = {static_cast<Py_intptr_t>(s.rows), static_cast<Py_intptr_t>(s.cols)};
    if (nd == 1)
      std::copy(s.data, s.data + s.rows, p);
    else
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(p, s.rows, s.cols) =
          Eigen::Map<const MatX>(s.data, s.rows, s.cols);
    auto& api = py::detail::npy_api::get();
    constexpr int flags = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_ALIGNED_ |
                          py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, doubleDescr(), nd, dims, nullptr, p, flags, nullptr);
    if (!a) throw py::error_already_set();
    auto view = py::reinterpret_steal<py::object>(a);
    if (api.PyArray_SetBaseObject_(a, base.inc_ref().ptr()) < 0) throw py::error_already_set();  // steals it
    out = std::move(view);
    return out;
  }
};
// The result's Python types, made with the C API (PyType_FromSpec): an attribute or item read
// through pybind11's dispatch costs about 0.3 us, through a getset or mp_subscript slot a tenth
// of that, and a result has about thirty quantities (bench/README.md, "Inspect").
// rnsim.Inspection holds the PyInspection in place; rnsim.InspectionArm and
// rnsim.InspectionEndEffector hold a reference to their Inspection and an index.
struct InspectionObject {
  PyObject_HEAD
  PyInspection r;
};
struct PartObject {
  PyObject_HEAD
  PyObject* of;  ///< the Inspection (a strong reference)
  int index;
};
PyInspection& inspectionOf(PyObject* o) { return reinterpret_cast<InspectionObject*>(o)->r; }

// the keys of `rnsim inspect --json`'s objects, in its order (the results' keys())
const std::vector<std::string> kInspectKeys = {"q", "total_mass", "center_of_mass", "H_b", "H_bm", "H_m", "Ht_b",
                                               "Ht_bm", "arms", "end_effectors"};
const std::vector<std::string> kArmKeys = {"name", "joints", "end_effectors", "Ht_bm", "Ht_bm_singular_values",
                                           "rns_block"};
const std::vector<std::string> kEndEffectorKeys = {"name", "position", "quaternion", "jacobian",
                                                   "generalized_jacobian"};

PyTypeObject* inspectionType = nullptr;
PyTypeObject* armType = nullptr;
PyTypeObject* endEffectorType = nullptr;

// a C++ exception inside a slot as the Python error it stands for
template <class F>
PyObject* guarded(F&& f) {
  try {
    return f().release().ptr();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const std::bad_alloc&) {
    PyErr_NoMemory();
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
  return nullptr;
}

py::object newPart(PyTypeObject* type, PyObject* of, int index) {
  PyObject* o = type->tp_alloc(type, 0);
  if (!o) throw py::error_already_set();
  auto* p = reinterpret_cast<PartObject*>(o);
  Py_INCREF(of);
  p->of = of;
  p->index = index;
  return py::reinterpret_steal<py::object>(o);
}

// {"angular": {"rank": r, "frozen": f} or {"follows": arm}, "full": ...}: `rnsim inspect --json`'s rns_block
py::dict rnsBlock(const InspectArm& a) {
  struct Keys {
    py::str angular{toString(CouplingKind::Angular)}, full{toString(CouplingKind::Full)}, rank{"rank"},
        frozen{"frozen"}, follows{"follows"};
  };
  static const Keys* const keys = new Keys();  // never destroyed: it outlives the interpreter
  const auto put = [](const py::handle& d, const py::handle& key, const py::handle& value) {
    if (PyDict_SetItem(d.ptr(), key.ptr(), value.ptr()) < 0) throw py::error_already_set();
  };
  py::dict blocks;
  for (int b = 0; b < 2; ++b) {
    const InspectArm::Block& k = a.block[b];
    py::dict block;
    if (!k.follows.empty()) {
      put(block, keys->follows, py::str(k.follows));
    } else {
      put(block, keys->rank, py::int_(k.rank));
      put(block, keys->frozen, py::bool_(k.frozen));
    }
    put(blocks, b == 0 ? keys->angular : keys->full, block);
  }
  return blocks;
}

// item k (in the order of kInspectKeys, kArmKeys, kEndEffectorKeys) of each type
py::object inspectionItem(PyObject* self, int k) {
  PyInspection& r = inspectionOf(self);
  switch (k) {
    case 1: return py::float_(r.data.total_mass);
    case 8:
    case 9: {
      const std::size_t count = k == 8 ? r.data.arms.size() : r.data.end_effectors.size();
      py::tuple t(count);
      for (std::size_t i = 0; i < count; ++i) {
        py::object part = newPart(k == 8 ? armType : endEffectorType, self, static_cast<int>(i));
        PyTuple_SET_ITEM(t.ptr(), static_cast<Py_ssize_t>(i), part.release().ptr());  // steals it
      }
      return std::move(t);
    }
    default: return r.array(k == 0 ? 0 : k - 1);  // q, then the arrays in slot order after total_mass
  }
}
py::object armItem(PyObject* self, int k) {
  const auto* p = reinterpret_cast<PartObject*>(self);
  PyInspection& r = inspectionOf(p->of);
  const InspectNames::Arm& n = r.names().arms[static_cast<std::size_t>(p->index)];
  switch (k) {
    case 0: return n.name;
    case 1: return n.joints;
    case 2: return n.end_effectors;
    case 3: return r.array(kTop + kPerArm * p->index);
    case 4: return r.array(kTop + kPerArm * p->index + 1);
    default: return rnsBlock(r.data.arms[static_cast<std::size_t>(p->index)]);
  }
}
py::object endEffectorItem(PyObject* self, int k) {
  const auto* p = reinterpret_cast<PartObject*>(self);
  PyInspection& r = inspectionOf(p->of);
  if (k == 0) return r.names().end_effectors[static_cast<std::size_t>(p->index)];
  return r.array(kTop + kPerArm * static_cast<int>(r.data.arms.size()) + kPerEndEffector * p->index + k - 1);
}

template <py::object (*Item)(PyObject*, int)>
PyObject* getItemSlot(PyObject* self, void* k) {
  return guarded([&] { return Item(self, static_cast<int>(reinterpret_cast<std::intptr_t>(k))); });
}
template <py::object (*Item)(PyObject*, int), const std::vector<std::string>* Keys>
PyObject* subscriptSlot(PyObject* self, PyObject* key) {
  if (PyUnicode_Check(key)) {
    Py_ssize_t size = 0;
    const char* s = PyUnicode_AsUTF8AndSize(key, &size);
    if (!s) return nullptr;
    for (std::size_t i = 0; i < Keys->size(); ++i)
      if ((*Keys)[i].size() == static_cast<std::size_t>(size) && std::memcmp((*Keys)[i].data(), s, size) == 0)
        return guarded([&] { return Item(self, static_cast<int>(i)); });
  }
  PyErr_SetObject(PyExc_KeyError, key);
  return nullptr;
}

void inspectionDealloc(PyObject* self) {
  PyTypeObject* type = Py_TYPE(self);
  inspectionOf(self).~PyInspection();
  type->tp_free(self);
  Py_DECREF(type);
}
void partDealloc(PyObject* self) {
  PyTypeObject* type = Py_TYPE(self);
  Py_DECREF(reinterpret_cast<PartObject*>(self)->of);
  type->tp_free(self);
  Py_DECREF(type);
}

// a type of the module: its getsets (never freed: the type refers to them), mp_subscript,
// keys as the class attribute _keys (python/rnsim/__init__.py makes it a Mapping)
template <py::object (*Item)(PyObject*, int), const std::vector<std::string>* Keys>
PyTypeObject* makeType(const char* name, int basicsize, destructor dealloc, const char* doc) {
  auto* getset = new PyGetSetDef[Keys->size() + 1]();
  for (std::size_t i = 0; i < Keys->size(); ++i)
    getset[i] = {(*Keys)[i].c_str(), &getItemSlot<Item>, nullptr, nullptr,
                 reinterpret_cast<void*>(static_cast<std::intptr_t>(i))};
  PyType_Slot slots[] = {{Py_tp_dealloc, reinterpret_cast<void*>(dealloc)},
                         {Py_tp_getset, getset},
                         {Py_mp_subscript, reinterpret_cast<void*>(&subscriptSlot<Item, Keys>)},
                         {Py_tp_doc, const_cast<char*>(doc)},
                         {0, nullptr}};
  PyType_Spec spec = {name, basicsize, 0, Py_TPFLAGS_DEFAULT | Py_TPFLAGS_DISALLOW_INSTANTIATION, slots};
  auto* type = reinterpret_cast<PyTypeObject*>(PyType_FromSpec(&spec));
  if (!type) throw py::error_already_set();
  py::handle(reinterpret_cast<PyObject*>(type)).attr("_keys") = names(*Keys);
  return type;
}

py::object inspectResult(const ModelPtr& m, InspectData&& d) {
  if (!m->inspect_names) m->inspect_names = std::make_unique<InspectNames>(inspectNames(d));
  PyObject* o = inspectionType->tp_alloc(inspectionType, 0);
  if (!o) throw py::error_already_set();
  new (&inspectionOf(o)) PyInspection();
  PyInspection& r = inspectionOf(o);
  r.model = m;
  r.data = std::move(d);
  return py::reinterpret_steal<py::object>(o);
}

// q as a C-order float64 array (numbers converted as numpy converts them), or a null object for
// something that is no array of numbers; the float64 descriptor made once
py::object doubleArrayOf(const py::handle& q) {
  auto& api = py::detail::npy_api::get();
  constexpr int flags = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_ALIGNED_ |
                        py::detail::npy_api::NPY_ARRAY_FORCECAST_ | py::detail::npy_api::NPY_ARRAY_ENSUREARRAY_;
  PyObject* a = api.PyArray_FromAny_(q.ptr(), doubleDescr(), 0, 0, flags, nullptr);
  if (!a) PyErr_Clear();
  return py::reinterpret_steal<py::object>(a);
}

py::object inspect(const ModelPtr& mp, const py::object& q_in) {
  const Model& model = mp->model;
  VecX q = VecX::Zero(model.njoints);
  if (!q_in.is_none()) {
    const py::object a = doubleArrayOf(q_in);
    if (!a || py::detail::array_proxy(a.ptr())->nd != 1)
      throw InputError("q: expected a list of " + std::to_string(model.njoints) + " joint values");
    const Py_intptr_t size = py::detail::array_proxy(a.ptr())->dimensions[0];
    const double* data = reinterpret_cast<const double*>(py::detail::array_proxy(a.ptr())->data);
    if (size == model.njoints)
      q = Eigen::Map<const VecX>(data, model.njoints);
    else  // the joints that mimic none (their followers filled in), as plan and `rnsim inspect --q` take them
      q = Eigen::Map<const VecX>(jointValuesFor(model, std::vector<double>(data, data + size), "q").data(), model.njoints);
    for (int j = 0; j < model.njoints; ++j)
      if (!std::isfinite(q[j]))
        throw InputError("q: joint '" + model.joint_names[j] + "' = " + numberText(q[j]) + " is not a finite number");
    // evaluated, as `rnsim inspect --q` does, with its warning
    warn(jointLimitWarnings(model, q, "q"), 1);
  }
  return inspectResult(mp, inspectModel(model, q));
}


/// A plan run here (kept in memory) or read from a plan file.
struct PyPlan {
  ModelPtr model;
  // run here
  std::optional<PlanJob> job;
  std::optional<PlanResult> result;
  nlohmann::json summary_;  ///< summary()'s
  // read from a file (load), or once saved: what simulate reads, as the CLI reads it
  std::optional<PlanFile> file;
  std::string path;  ///< the file it was read from or saved to ("" before)

  /// The summary `rnsim plan` prints for the run ('out': the file saved to, or null), made at
  /// the first read (null for a plan read from a file: the package reads it from the file)
  const nlohmann::json& summary() {
    if (summary_.is_null() && result) summary_ = planSummaryJson("", *result, job->plan);
    if (result) summary_["out"] = path.empty() ? nlohmann::json(nullptr) : nlohmann::json(path);
    return summary_;
  }

  /// The plan as simulate takes it: the file read back when there is one, else the run's motion
  /// (plannedMotionOf: the values the file would give) with what the writer records of the model.
  PlanFile motion() const {
    if (file) return *file;
    PlanFile f;
    static_cast<PlannedMotion&>(f) = plannedMotionOf(job->plan, *result, path.empty() ? "plan" : path);
    f.path = path;
    f.urdf = model->model.urdf_text;
    for (const auto& [name, value] : model->model.locked) f.locked[name] = value;
    f.joint_names = model->model.joint_names;
    return f;
  }
};
using PlanPtr = std::shared_ptr<PyPlan>;

struct PySimulation {
  ModelPtr model;
  PlanFile plan;
  SimulateConfig config;  ///< as given (the file's /config/yaml; its attributes: resolved for the plan)
  SimulateResult result;
  nlohmann::json summary;
};
using SimulationPtr = std::shared_ptr<PySimulation>;

ModelPtr modelFromFile(const std::string& path, const std::map<std::string, double>& locked) {
  auto m = std::make_shared<PyModel>();
  cli::checkInputFile(path, "path", "model file");
  m->model = loadModelFile(path, UrdfOptions{locked});
  m->path = path;
  m->locked = locked;
  return m;
}

ModelPtr modelFromString(const std::string& text, const std::string& source,
                         const std::map<std::string, double>& locked) {
  auto m = std::make_shared<PyModel>();
  m->model = parseUrdfString(text, source, UrdfOptions{locked});
  m->locked = locked;
  return m;
}

PlanPtr plan(const ModelPtr& model, const py::object& q0, const py::object& qf, const py::dict& options) {
  for (const auto& [k, v] : options)
    for (const char* name : {"q0", "qf"})
      if (PyUnicode_Check(k.ptr()) && PyUnicode_CompareWithASCIIString(k.ptr(), name) == 0)
        throw InputError(std::string("rnsim.plan: ") + name + " is given as an argument, not as an option");
  GivenValues given = givenValues(planOptions(), options, "rnsim.plan");
  // q0, qf: one list each; the option text would flatten a 2-D array's rows into one list
  for (const auto& [name, value] : {std::pair<const char*, const py::object&>{"q0", q0}, {"qf", qf}}) {
    if (value.is_none()) continue;  // not given
    if (!py::isinstance<py::str>(value)) {
      const py::object a = doubleArrayOf(value);
      if (a && py::detail::array_proxy(a.ptr())->nd >= 2) {
        const auto* arr = py::detail::array_proxy(a.ptr());
        std::string shape;
        for (int d = 0; d < arr->nd; ++d) shape += (d ? ", " : "") + std::to_string(arr->dimensions[d]);
        throw InputError(std::string(name) + ": expected a 1-D list of " + std::to_string(model->model.njoints) +
                         " joint values, got an array of shape (" + shape + ")");
      }
    }
    std::string text = optionText(value, name);
    if (text.empty()) throw InputError(std::string(name) + ": empty value");
    given[name] = {std::move(text), name};
  }
  PlanJob job;
  job.model = model->path;
  job.locked = model->locked;
  PlanConfig& cfg = job.plan;
  implyPlanMethod(given);  // ee_goal without method: shooting, as on the command line
  applyOptions(planOptions(), cfg, given);
  if (cfg.q0.empty()) throw InputError("q0: required");
  if (!cfg.qf.empty() && !cfg.ee_goals.empty())
    throw InputError("qf: give either qf or ee_goal (the joints then end where the solve puts them), not both");
  if (cfg.qf.empty() && cfg.ee_goals.empty()) throw InputError("qf: required (or ee_goal with method='shooting')");
  auto p = std::make_shared<PyPlan>();
  p->model = model;
  PlanResult r;
  {
    py::gil_scoped_release unlocked;  // runPlan touches no Python object
    const Model& m = model->model;
    try {
      cfg.validate(m);
    } catch (const InputError& e) {
      // the option as a keyword is spelt method='shooting' here, not --method shooting
      std::string message = e.what();
      const std::string cli = "(--method shooting)";
      if (const auto at = message.find(cli); at != std::string::npos) message.replace(at, cli.size(), "(method='shooting')");
      throw InputError(message);
    }
    cfg = cfg.resolvedFor(m);
    r = runPlan(m, cfg);
    cfg.tf = r.tf;  // as the CLI records it
    if (!cfg.ee_goals.empty() && r.shooting.end_joint_position.size() == m.njoints)
      cfg.qf.assign(r.shooting.end_joint_position.data(), r.shooting.end_joint_position.data() + m.njoints);
  }
  const std::vector<std::string> warnings = planWarnings(r, cfg, model->model);
  p->job = std::move(job);
  p->result = std::move(r);
  warn(warnings, 2);
  return p;
}

// the plan file `rnsim plan` writes for this run, its /config recording out = path
void writePlan(const PyPlan& p, const std::string& path) {
  if (!p.result) throw InputError(path + ": this plan was read from " + p.path + ": copy that file instead");
  PlanJob job = *p.job;
  job.out = path;
  writePlanFile(path, p.model->model, job, *p.result);
}

void savePlan(PyPlan& p, const std::string& path, bool force) {
  std::vector<cli::InputFile> inputs;
  if (!p.model->path.empty()) inputs.push_back({"the model file", p.model->path});
  cli::checkOutputFile(path, "save", inputs, force, "force=True");
  writePlan(p, path);
  p.job->out = path;
  p.path = path;
}

PlanPtr loadPlan(const std::string& path) {
  checkPlanInput(path, "path");  // a plan file, or SWEEP.h5:/trajectories/I
  auto p = std::make_shared<PyPlan>();
  PlanFile f = readPlanFile(path);
  auto m = std::make_shared<PyModel>();
  m->model = modelOfPlan(f, path + ":/model/urdf");
  m->locked = f.locked;
  p->model = std::move(m);
  p->file = std::move(f);
  p->path = path;
  return p;
}

SimulationPtr simulate(const PlanPtr& plan, const py::dict& options) {
  const GivenValues given = givenValues(simulateOptions(), options, "rnsim.simulate");
  SimulateConfig cfg;
  applyOptions(simulateOptions(), cfg, given);
  cfg.validate();
  auto s = std::make_shared<PySimulation>();
  s->model = plan->model;
  s->plan = plan->motion();
  warn(simulateWarnings(s->model->model, s->plan, cfg, plan->path.empty() ? std::string("the plan") : plan->path), 2);
  {
    py::gil_scoped_release unlocked;
    s->result = runSimulation(s->model->model, s->plan, cfg);
    s->config = cfg;
  }
  s->summary = simulateSummaryJson("", s->result);
  s->summary["out"] = nullptr;
  return s;
}

void writeSimulation(const PySimulation& s, const std::string& path) {
  writeSimulationFile(path, s.model->model, s.plan, s.config, s.result);
}

void saveSimulation(PySimulation& s, const std::string& path, bool force) {
  std::vector<cli::InputFile> inputs;
  if (!s.plan.path.empty()) inputs.push_back({"the plan file", planLocation(s.plan.path).file});
  cli::checkOutputFile(path, "save", inputs, force, "force=True");
  writeSimulation(s, path);
  s.summary["out"] = path;
}

// the time samples without a copy: the array's base keeps the handle alive
template <class Handle>
py::array timeView(const std::shared_ptr<Handle>& h, const std::vector<double>& t) {
  return py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(t.size())}, {sizeof(double)}, t.data(),
                   py::cast(h));
}

// ---- C++ timings for bench/bench_python.py, in the same process as the Python calls they are
// compared with (the C++ side of each ratio); seconds per call of each of `reps` calls ----

// the calling thread's CPU time, s (time.thread_time() in Python): time the thread spent
// descheduled, while other processes ran on its core, does not count
double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// inspect: `reps` calls timed as one block (no clock read between calls); returns the mean
double benchInspect(const ModelPtr& model, const py::array_t<double, py::array::forcecast>& q, int reps) {
  const VecX qv = Eigen::Map<const VecX>(q.data(), q.size());
  py::gil_scoped_release unlocked;
  double sink = 0.0;
  const double t0 = threadSeconds();
  for (int i = 0; i < reps; ++i) sink += inspectModel(model->model, qv).total_mass;
  const double t = threadSeconds() - t0;
  if (sink < 0) throw std::logic_error("unreachable");
  return t / reps;
}

// the binding's own part of a model.inspect call, mean seconds per result (the GIL held): the
// result object made from an InspectData and dropped, `reps` times, timed as one block, minus the
// same loop that only copies and drops the InspectData (each result takes a copy of it)
double benchInspectResult(const ModelPtr& model, const py::array_t<double, py::array::forcecast>& q, int reps) {
  const InspectData d = inspectModel(model->model, Eigen::Map<const VecX>(q.data(), q.size()));
  inspectResult(model, InspectData(d));
  double t0 = threadSeconds();
  for (int i = 0; i < reps; ++i) inspectResult(model, InspectData(d));
  const double with = threadSeconds() - t0;
  double sink = 0.0;
  t0 = threadSeconds();
  for (int i = 0; i < reps; ++i) sink += InspectData(d).total_mass;
  const double without = threadSeconds() - t0;
  if (sink < 0) throw std::logic_error("unreachable");
  return (with - without) / reps;
}

// what a C++ caller does for one plan: the options applied through the table, validated,
// resolved, runPlan (samples kept), the result destroyed; the calling thread's CPU seconds
double timedPlan(const Model& model, const GivenValues& given) {
  const double t0 = threadSeconds();
  long samples = 0;
  {
    PlanConfig cfg;
    applyOptions(planOptions(), cfg, given);
    cfg.validate(model);
    cfg = cfg.resolvedFor(model);
    const PlanResult r = runPlan(model, cfg);
    samples = r.samples;
  }
  const double t = threadSeconds() - t0;
  if (samples < 0) throw std::logic_error("unreachable");
  return t;
}

GivenValues benchGiven(const py::object& q0, const py::object& qf, const py::dict& options) {
  py::dict all;
  for (const auto& [key, value] : options) all[key] = value;
  all["q0"] = q0;
  all["qf"] = qf;
  return givenValues(planOptions(), all, "bench");
}

// one plan `reps` times on the calling thread; the CPU time of each
std::vector<double> benchPlan(const ModelPtr& model, const py::object& q0, const py::object& qf, const py::dict& options,
                              int reps) {
  const GivenValues given = benchGiven(q0, qf, options);
  std::vector<double> t(static_cast<std::size_t>(reps));
  py::gil_scoped_release unlocked;
  for (double& ti : t) ti = timedPlan(model->model, given);
  return t;
}

// the plans q0 -> each goal on `threads` threads that never touch Python (the calling thread
// and threads - 1 started here), each taking the next plan when it has finished one, as the
// sweep's workers do; returns (wall seconds of the batch, the CPU seconds of each plan)
py::tuple benchPlans(const ModelPtr& model, const py::object& q0, const std::vector<py::object>& goals,
                     const py::dict& options, int threads) {
  if (threads < 1) throw InputError("threads: must be >= 1");
  std::vector<GivenValues> given;
  for (const py::object& g : goals) given.push_back(benchGiven(q0, g, options));
  std::vector<double> cpu(given.size());
  double wall = 0.0;
  std::exception_ptr failure;
  {
    py::gil_scoped_release unlocked;
    std::atomic<std::size_t> next{0};
    std::mutex failure_lock;
    const auto work = [&] {
      for (std::size_t i; (i = next++) < given.size();) {
        try {
          cpu[i] = timedPlan(model->model, given[i]);
        } catch (...) {
          const std::lock_guard<std::mutex> g(failure_lock);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> others;
    for (int t = 1; t < threads; ++t) others.emplace_back(work);
    work();
    for (std::thread& t : others) t.join();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (failure) std::rethrow_exception(failure);
  return py::make_tuple(wall, cpu);
}

}  // namespace

PYBIND11_MODULE(_rnsim, m) {
  m.doc() = "rnsim: reactionless motion of free-floating multi-arm robots (docs/python.md)";

  // rnsim.Error <- InputError (also a ValueError), NumericalError; what() is the CLI's one line
  static PyObject* error = PyErr_NewException("rnsim.Error", PyExc_Exception, nullptr);
  static PyObject* input_error = PyErr_NewException(
      "rnsim.InputError", py::make_tuple(py::handle(error), py::handle(PyExc_ValueError)).release().ptr(), nullptr);
  static PyObject* numerical_error = PyErr_NewException("rnsim.NumericalError", error, nullptr);
  m.attr("Error") = py::handle(error);
  m.attr("InputError") = py::handle(input_error);
  m.attr("NumericalError") = py::handle(numerical_error);
  m.attr("RnsimWarning") = py::handle(rnsimWarning());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical_error, e.what());
    } catch (const rnsim::Error& e) {
      PyErr_SetString(error, e.what());
    }
  });

  m.attr("version") = rnsimVersion();
  m.attr("git_revision") = rnsimGitRevision();

  py::class_<PyModel, std::shared_ptr<PyModel>>(m, "Model")
      .def_static("_from_file", [](const std::string& path, const std::map<std::string, double>& locked) {
        return modelFromFile(path, locked);
      })
      .def_static("_from_string", [](const std::string& text, const std::string& source,
                                     const std::map<std::string, double>& locked) {
        return modelFromString(text, source, locked);
      })
      .def_property_readonly("name", [](const PyModel& p) { return p.model.name; })
      .def_property_readonly("source", [](const PyModel& p) { return p.model.source; })
      .def_property_readonly("path", [](const PyModel& p) { return p.path; })
      .def_property_readonly("urdf", [](const PyModel& p) { return p.model.urdf_text; })
      .def_property_readonly("joint_names", [](const PyModel& p) { return p.model.joint_names; })
      .def_property_readonly("joint_types", [](const PyModel& p) {
        std::vector<std::string> t;
        for (JointType j : p.model.joint_type) t.push_back(toString(j));
        return t;
      })
      .def_property_readonly("lower_limits", [](const PyModel& p) { return toVector(p.model.lower); })
      .def_property_readonly("upper_limits", [](const PyModel& p) { return toVector(p.model.upper); })
      .def_property_readonly("end_effectors", [](const PyModel& p) {
        std::vector<std::string> e;
        for (int f : p.model.end_effectors) e.push_back(p.model.frames[f].name);
        return e;
      })
      .def_property_readonly("arms", [](const PyModel& p) {
        py::list arms;
        for (const Arm& a : p.model.arms) {
          py::dict d;
          d["name"] = a.name;
          d["joints"] = std::vector<std::string>(p.model.joint_names.begin() + a.first_joint,
                                                 p.model.joint_names.begin() + a.first_joint + a.num_joints);
          std::vector<std::string> ee;
          for (int e : a.end_effectors) ee.push_back(p.model.frames[p.model.end_effectors[e]].name);
          d["end_effectors"] = ee;
          arms.append(d);
        }
        return arms;
      })
      .def_property_readonly("total_mass", [](const PyModel& p) { return p.model.total_mass; })
      .def_property_readonly("locked", [](const PyModel& p) { return p.locked; })
      .def_property_readonly("warnings", [](const PyModel& p) { return p.model.warnings; })
      .def("inspect", &inspect, py::arg("q") = py::none());

  // inspect's result: attributes and, as the dict it was, items by the keys of `rnsim inspect
  // --json` (python/rnsim/__init__.py adds keys(), items(), to_dict() and the rest of a Mapping)
  inspectionType = makeType<inspectionItem, &kInspectKeys>(
      "rnsim.Inspection", sizeof(InspectionObject), inspectionDealloc,
      "model.inspect(q): what `rnsim inspect --json` prints, as attributes (m.H_b) and items (m['H_b'])");
  armType = makeType<armItem, &kArmKeys>("rnsim.InspectionArm", sizeof(PartObject), partDealloc,
                                         "An arm of model.inspect(q)'s result (m.arms[i])");
  endEffectorType = makeType<endEffectorItem, &kEndEffectorKeys>(
      "rnsim.InspectionEndEffector", sizeof(PartObject), partDealloc,
      "An end effector of model.inspect(q)'s result (m.end_effectors[i])");
  m.attr("Inspection") = py::handle(reinterpret_cast<PyObject*>(inspectionType));
  m.attr("InspectionArm") = py::handle(reinterpret_cast<PyObject*>(armType));
  m.attr("InspectionEndEffector") = py::handle(reinterpret_cast<PyObject*>(endEffectorType));

  py::class_<PyPlan, std::shared_ptr<PyPlan>>(m, "_Plan")
      .def_property_readonly("model", [](const PyPlan& p) { return p.model; })
      .def_property_readonly("in_memory", [](const PyPlan& p) { return p.result.has_value(); })
      .def_property_readonly("path", [](const PyPlan& p) { return p.path; })
      .def_property_readonly("summary", [](PyPlan& p) { return fromJson(p.summary()); })
      .def_property_readonly("time", [](const std::shared_ptr<PyPlan>& p) {
        return timeView(p, p->result ? p->result->time : p->file->time);
      })
      .def_property_readonly("state", [](const PyPlan& p) {
        if (!p.result) throw InputError("state: only a plan run here keeps it (read trajectory instead)");
        return stack(p.result->state);
      })
      .def("save", &savePlan, py::arg("path"), py::arg("force") = false)
      .def("_write", &writePlan);
  m.def("_plan", &plan);
  m.def("_load_plan", &loadPlan);
  m.def("_summary_of_file", [](const std::string& path) { return fromJson(summaryJsonOfFile(path)); });

  py::class_<PySimulation, std::shared_ptr<PySimulation>>(m, "_Simulation")
      .def_property_readonly("model", [](const PySimulation& s) { return s.model; })
      .def_property_readonly("summary", [](const PySimulation& s) { return fromJson(s.summary); })
      .def_property_readonly("time", [](const std::shared_ptr<PySimulation>& s) { return timeView(s, s->result.time); })
      .def_property_readonly("state", [](const PySimulation& s) { return stack(s.result.state); })
      .def_property_readonly("acceleration", [](const PySimulation& s) { return stack(s.result.accel); })
      .def_property_readonly("path", [](const PySimulation& s) { return s.summary["out"].is_string() ? s.summary["out"].get<std::string>() : std::string(); })
      .def("save", &saveSimulation, py::arg("path"), py::arg("force") = false)
      .def("_write", &writeSimulation);
  m.def("_simulate", &simulate);
  m.def("_bench_inspect", &benchInspect);
  m.def("_bench_inspect_result", &benchInspectResult);
  m.def("_bench_plan", &benchPlan);
  m.def("_bench_plans", &benchPlans);
}
