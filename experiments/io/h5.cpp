/// \file h5.cpp
/// The HDF5 C API behind h5.hpp. This is the only file in rnsim that calls HDF5:
/// every call's return code goes through check(), which turns a negative status into an IoError
/// carrying the innermost message of HDF5's error stack.
#include "experiments/io/h5.hpp"

#include "experiments/io/temp_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

namespace rnsim::h5 {

namespace detail {

/// What every object of one file shares: the names used in messages and the open/commit state.
struct FileState {
  std::string path;       // final path: the file name in every message
  std::string temp_path;  // the file actually written until commit (empty when read-only)
  bool writable = false;
  bool open = false;
  bool committed = false;
  Handle file;  // the H5F identifier (H5F_CLOSE_STRONG)
  // live appendable datasets, flushed by commit()
  std::vector<std::shared_ptr<AppendState>> appendables;
  // first failure met by a destructor, raised by commit()
  std::string deferred_error;

  FileState() = default;
  FileState(const FileState&) = delete;
  FileState& operator=(const FileState&) = delete;
  /// forgets the temporary file for the signal handler (io/temp_files.hpp) whatever happened to it
  ~FileState() {
    if (!temp_path.empty()) io::unregisterTemporaryFile(temp_path);
  }

  /// Marks the file closed, drops the appendables' identifiers, closes the file and so every
  /// object in it; returns the H5Fclose status.
  herr_t close() noexcept;
};

/// State of one appendable dataset, shared by the AppendableDataset and its file's registry.
struct AppendState {
  std::string path;              // dataset path inside the file
  Handle dset;                   // the dataset
  Handle file_space;             // its dataspace, kept at the dataset's extent
  Handle mem_space;              // 1-D space over the buffer
  std::vector<hsize_t> dims;     // (rank) current extent
  std::vector<hsize_t> maxdims;  // (rank) H5S_UNLIMITED, row_dims...
  std::vector<hsize_t> start;    // (rank) hyperslab of the rows being written
  std::vector<hsize_t> count;    // (rank)
  hsize_t row_size = 0;          // doubles per row
  hsize_t chunk_rows = 0;        // rows per chunk = rows in the buffer
  hsize_t rows_written = 0;      // rows already in the file
  hsize_t rows_buffered = 0;     // rows waiting in buffer
  std::vector<double> buffer;    // (chunk_rows * row_size)
  std::string failure;           // set once a flush failed: the message
};

}  // namespace detail

namespace {

using detail::AppendState;
using detail::FileState;

// ---- error reporting ----

/// The innermost entry of the HDF5 error stack, copied out during the walk.
struct StackEntry {
  bool found = false;
  hid_t maj = H5I_INVALID_HID;
  hid_t min = H5I_INVALID_HID;
  std::string desc;
};

herr_t takeInnermost(unsigned n, const H5E_error2_t* err, void* data) noexcept {
  // walking upward, entry 0 is where the error was first detected
  auto* entry = static_cast<StackEntry*>(data);
  if (n != 0 || err == nullptr) return H5_ITER_STOP;
  try {
    entry->maj = err->maj_num;
    entry->min = err->min_num;
    entry->desc = err->desc != nullptr ? err->desc : "";
    entry->found = true;
  } catch (...) {
    entry->found = false;
  }
  return H5_ITER_STOP;
}

std::string messageText(hid_t msg) {
  char buf[128] = {};
  if (msg < 0 || H5Eget_msg(msg, nullptr, buf, sizeof buf) < 0) return "?";
  return buf;
}

/// The innermost HDF5 error as "desc (major; minor)"; clears the stack.
std::string hdf5Message() {
  StackEntry entry;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, takeInnermost, &entry);
  std::string text;
  if (entry.found) {
    text = entry.desc.empty() ? std::string("error") : entry.desc;
    text += " (" + messageText(entry.maj) + "; " + messageText(entry.min) + ")";
  } else {
    text = "unknown HDF5 error";
  }
  H5Eclear2(H5E_DEFAULT);
  return text;
}

/// Throws "<file>: cannot <action> <object>: <innermost HDF5 error>".
[[noreturn]] void failHdf5(const std::string& file, const char* action, const std::string& object) {
  const std::string hdf5 = hdf5Message();
  throw IoError(file + ": cannot " + action + " " + object + ": " + hdf5);
}

/// Throws "<file>: cannot <action> <object>: <reason>" for errors found outside HDF5.
[[noreturn]] void fail(const std::string& file, const char* action, const std::string& object,
                       const std::string& reason) {
  throw IoError(file + ": cannot " + action + " " + object + ": " + reason);
}

/// Returns `status` when it is not negative, throws the HDF5 error otherwise.
template <class T>
T check(T status, const std::string& file, const char* action, const std::string& object) {
  if (status < 0) failHdf5(file, action, object);
  return status;
}

/// Errors arrive as exceptions, so HDF5 must not print them (per thread in thread-safe builds).
void silenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// ---- strings ----

/// Empty when `s` is valid UTF-8 without NUL, otherwise what is wrong with it.
std::string textProblem(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    if (c == 0) return "string contains NUL at byte " + std::to_string(i);
    // expected length and smallest code point for this lead byte
    std::size_t len = 0;
    unsigned long cp = 0, min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    } else {
      return "string is not valid UTF-8 at byte " + std::to_string(i);
    }
    if (i + len > n) return "string is not valid UTF-8 at byte " + std::to_string(i);
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80)
        return "string is not valid UTF-8 at byte " + std::to_string(i);
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
      return "string is not valid UTF-8 at byte " + std::to_string(i);
    i += len;
  }
  return {};
}

/// The variable-length UTF-8 string type.
Handle vlenUtf8(const std::string& file, const std::string& object) {
  Handle t(check(H5Tcopy(H5T_C_S1), file, "create string type for", object));
  check(H5Tset_size(t.get(), H5T_VARIABLE), file, "create string type for", object);
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), file, "create string type for", object);
  return t;
}

// ---- dataspaces and property lists ----

/// prod(dims); throws when it overflows.
hsize_t elementCount(const std::vector<std::size_t>& dims, const std::string& file,
                     const std::string& object) {
  hsize_t n = 1;
  for (std::size_t d : dims) {
    if (d != 0 && n > std::numeric_limits<hsize_t>::max() / d)
      fail(file, "create", object, "element count overflows");
    n *= d;
  }
  return n;
}

/// A scalar dataspace for null dims, otherwise a simple one of shape *dims.
Handle makeSpace(const std::vector<std::size_t>* dims, const std::string& file,
                 const std::string& object) {
  if (dims == nullptr || dims->empty())
    return Handle(check(H5Screate(H5S_SCALAR), file, "create dataspace for", object));
  const std::vector<hsize_t> h(dims->begin(), dims->end());
  return Handle(check(H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr), file,
                      "create dataspace for", object));
}

/// Link creation list that creates missing intermediate groups.
Handle intermediateLcpl(const std::string& file, const std::string& object) {
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), file, "create property list for", object));
  check(H5Pset_create_intermediate_group(lcpl.get(), 1), file, "create property list for", object);
  return lcpl;
}

/// Object creation list (group or dataset) that records no modification times.
Handle untimedCpl(hid_t cls, const std::string& file, const std::string& object) {
  Handle cpl(check(H5Pcreate(cls), file, "create property list for", object));
  check(H5Pset_obj_track_times(cpl.get(), 0), file, "create property list for", object);
  return cpl;
}

std::vector<std::size_t> spaceDims(hid_t space, const std::string& file,
                                   const std::string& object) {
  const int rank = check(H5Sget_simple_extent_ndims(space), file, "query shape of", object);
  std::vector<hsize_t> h(static_cast<std::size_t>(rank));
  if (rank > 0)
    check(H5Sget_simple_extent_dims(space, h.data(), nullptr), file, "query shape of", object);
  return std::vector<std::size_t>(h.begin(), h.end());
}

// ---- reading datasets and attributes alike ----

/// A dataset or attribute identifier with the matching get/read calls.
struct Source {
  hid_t id;
  bool attribute;
  const std::string& file;
  const std::string& object;  // as shown in messages

  Handle type() const {
    return Handle(
        check(attribute ? H5Aget_type(id) : H5Dget_type(id), file, "query type of", object));
  }
  Handle space() const {
    return Handle(
        check(attribute ? H5Aget_space(id) : H5Dget_space(id), file, "query shape of", object));
  }
  void read(hid_t mem_type, void* buf) const {
    check(attribute ? H5Aread(id, mem_type, buf)
                    : H5Dread(id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf),
          file, "read", object);
  }
};

/// Reads all elements converted to mem_type (double or long long); the type class must be
/// H5T_INTEGER, or H5T_FLOAT when allow_float.
template <class T>
std::vector<T> readNumbers(const Source& src, hid_t mem_type, bool allow_float,
                           std::vector<std::size_t>* dims) {
  const Handle type = src.type();
  const H5T_class_t cls = H5Tget_class(type.get());
  check(static_cast<int>(cls), src.file, "query type of", src.object);
  if (!(cls == H5T_INTEGER || (allow_float && cls == H5T_FLOAT)))
    fail(
        src.file, "read", src.object,
        allow_float ? "not a numeric dataset or attribute" : "not an integer dataset or attribute");
  const Handle space = src.space();
  const hssize_t n =
      check(H5Sget_simple_extent_npoints(space.get()), src.file, "query shape of", src.object);
  if (dims != nullptr) *dims = spaceDims(space.get(), src.file, src.object);
  std::vector<T> out(static_cast<std::size_t>(n));
  if (n > 0) src.read(mem_type, out.data());
  return out;
}

/// Reads all elements of a string dataset or attribute (variable- or fixed-length).
std::vector<std::string> readText(const Source& src) {
  const Handle type = src.type();
  const H5T_class_t cls = H5Tget_class(type.get());
  check(static_cast<int>(cls), src.file, "query type of", src.object);
  if (cls != H5T_STRING) fail(src.file, "read", src.object, "not a string dataset or attribute");
  const Handle space = src.space();
  const hssize_t n =
      check(H5Sget_simple_extent_npoints(space.get()), src.file, "query shape of", src.object);
  std::vector<std::string> out;
  if (n == 0) return out;
  out.reserve(static_cast<std::size_t>(n));
  const H5T_cset_t cset = H5Tget_cset(type.get());
  check(static_cast<int>(cset), src.file, "query type of", src.object);
  const htri_t variable =
      check(H5Tis_variable_str(type.get()), src.file, "query type of", src.object);
  Handle mem(check(H5Tcopy(H5T_C_S1), src.file, "create string type for", src.object));
  check(H5Tset_cset(mem.get(), cset), src.file, "create string type for", src.object);
  if (variable > 0) {
    // variable-length: HDF5 allocates each string, reclaimed below whatever happens
    check(H5Tset_size(mem.get(), H5T_VARIABLE), src.file, "create string type for", src.object);
    std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
    src.read(mem.get(), ptrs.data());
    struct Reclaim {
      hid_t mem, space;
      std::vector<char*>& ptrs;
      ~Reclaim() {
#if H5_VERSION_GE(1, 12, 0)
        H5Treclaim(mem, space, H5P_DEFAULT, ptrs.data());
#else
        H5Dvlen_reclaim(mem, space, H5P_DEFAULT, ptrs.data());
#endif
      }
    } reclaim{mem.get(), space.get(), ptrs};
    for (const char* p : ptrs) out.emplace_back(p != nullptr ? p : "");
  } else {
    // fixed-length: cut at the first NUL, drop space padding
    const std::size_t size = H5Tget_size(type.get());
    if (size == 0) fail(src.file, "read", src.object, "string type of size 0");
    const H5T_str_t pad = H5Tget_strpad(type.get());
    check(H5Tset_size(mem.get(), size), src.file, "create string type for", src.object);
    check(H5Tset_strpad(mem.get(), H5T_STR_NULLPAD), src.file, "create string type for",
          src.object);
    std::vector<char> buf(size * static_cast<std::size_t>(n));
    src.read(mem.get(), buf.data());
    for (hssize_t i = 0; i < n; ++i) {
      const char* p = buf.data() + static_cast<std::size_t>(i) * size;
      std::string s(p, strnlen(p, size));
      if (pad == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
      out.push_back(std::move(s));
    }
  }
  return out;
}

/// The only element of `values`; throws unless there is exactly one.
template <class T>
T single(std::vector<T> values, const std::string& file, const std::string& object) {
  if (values.size() != 1)
    fail(file, "read", object, "expected 1 element, got " + std::to_string(values.size()));
  return std::move(values.front());
}

/// Name collector for H5Literate / H5Aiterate2.
herr_t collectLink(hid_t, const char* name, const H5L_info_t*, void* data) noexcept {
  try {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;
  }
}
herr_t collectAttribute(hid_t, const char* name, const H5A_info_t*, void* data) noexcept {
  try {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  } catch (...) {
    return -1;
  }
}

/// Unique temporary names within this process: "<final>.part-<pid>-<n>".
std::string temporaryPath(const std::string& final_path) {
  static std::atomic<unsigned long> counter{0};
  return final_path + ".part-" + std::to_string(static_cast<long>(::getpid())) + "-" +
         std::to_string(counter.fetch_add(1));
}

/// The directory part of `path` ("." when there is none).
std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

/// Writes the buffered rows of `a`: grow the dataset and the cached file space, select the new
/// rows, write them. Allocates nothing on success; a failure is remembered in a.failure.
void flushRows(const FileState& fs, AppendState& a) {
  if (!fs.open)
    fail(fs.path, "write rows of", "dataset " + a.path,
         fs.committed ? "file already committed" : "file already closed");
  if (!a.failure.empty()) throw IoError(a.failure);
  if (a.rows_buffered == 0) return;
  try {
    a.dims[0] = a.rows_written + a.rows_buffered;
    check(H5Dset_extent(a.dset.get(), a.dims.data()), fs.path, "extend dataset", a.path);
    check(H5Sset_extent_simple(a.file_space.get(), static_cast<int>(a.dims.size()), a.dims.data(),
                               a.maxdims.data()),
          fs.path, "extend dataspace of", a.path);
    a.start[0] = a.rows_written;
    a.count[0] = a.rows_buffered;
    check(H5Sselect_hyperslab(a.file_space.get(), H5S_SELECT_SET, a.start.data(), nullptr,
                              a.count.data(), nullptr),
          fs.path, "select rows of", a.path);
    const hsize_t mem_start = 0, mem_count = a.rows_buffered * a.row_size;
    check(H5Sselect_hyperslab(a.mem_space.get(), H5S_SELECT_SET, &mem_start, nullptr, &mem_count,
                              nullptr),
          fs.path, "select buffer of", a.path);
    check(H5Dwrite(a.dset.get(), H5T_NATIVE_DOUBLE, a.mem_space.get(), a.file_space.get(),
                   H5P_DEFAULT, a.buffer.data()),
          fs.path, "write rows of dataset", a.path);
  } catch (const IoError& e) {
    a.failure = e.what();
    throw;
  }
  a.rows_written += a.rows_buffered;
  a.rows_buffered = 0;
}

}  // namespace

// ==== Handle ====

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) reset(other.release());
  return *this;
}

bool Handle::valid() const noexcept { return id_ >= 0 && H5Iis_valid(id_) > 0; }

void Handle::reset(hid_t id) noexcept {
  close();
  id_ = id < 0 ? H5I_INVALID_HID : id;
}

hid_t Handle::release() noexcept {
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  return id;
}

herr_t Handle::close() noexcept {
  const hid_t id = release();
  if (id < 0 || H5Iis_valid(id) <= 0) return 0;
  // the matching close for each kind of identifier
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      return H5Fclose(id);
    case H5I_GROUP:
      return H5Gclose(id);
    case H5I_DATASET:
      return H5Dclose(id);
    case H5I_DATASPACE:
      return H5Sclose(id);
    case H5I_DATATYPE:
      return H5Tclose(id);
    case H5I_ATTR:
      return H5Aclose(id);
    case H5I_GENPROP_LST:
      return H5Pclose(id);
    default:
      return H5Idec_ref(id) < 0 ? -1 : 0;
  }
}

// ==== FileState ====

herr_t detail::FileState::close() noexcept {
  open = false;
  // strong close invalidates these identifiers; forget them rather than close twice
  for (auto& a : appendables) a->dset.release();
  appendables.clear();
  return file.close();
}

// ==== Object ====

Object::Object(Handle id, std::shared_ptr<FileState> file, std::string path) noexcept
    : id_(std::move(id)), file_(std::move(file)), path_(std::move(path)) {}

Object::~Object() {
  // a closed file already closed this object
  if (file_ && !file_->open) id_.release();
}

Object& Object::operator=(Object&& other) noexcept {
  if (this != &other) {
    if (file_ && !file_->open) id_.release();
    id_ = std::move(other.id_);
    file_ = std::move(other.file_);
    path_ = std::move(other.path_);
  }
  return *this;
}

FileState& Object::live(const char* action, const std::string& name) const {
  if (!file_)
    throw IoError(std::string("h5: cannot ") + action + " " + name +
                  ": empty object (default-constructed or moved-from)");
  if (!file_->open)
    fail(file_->path, action, name,
         std::string("file already ") + (file_->committed ? "committed" : "closed") +
             " (its objects are closed by commit() and by the File's destruction)");
  return *file_;
}

FileState& Object::writable(const char* action, const std::string& name) const {
  FileState& fs = live(action, name);
  if (!fs.writable) fail(fs.path, action, name, "file is opened read-only");
  return fs;
}

std::string Object::childPath(const std::string& name) const {
  if (!name.empty() && name.front() == '/') return name;
  return path_ == "/" ? "/" + name : path_ + "/" + name;
}

void Object::writeAttribute(const std::string& name, hid_t file_type, hid_t mem_type,
                            const std::vector<std::size_t>* dims, const void* buf) {
  const std::string what = "attribute " + name + " of " + path_;
  const FileState& fs = writable("write", what);
  const Handle space = makeSpace(dims, fs.path, what);
  // replace an attribute of the same name
  if (check(H5Aexists(id_.get(), name.c_str()), fs.path, "query", what) > 0)
    check(H5Adelete(id_.get(), name.c_str()), fs.path, "replace", what);
  const Handle attr(
      check(H5Acreate2(id_.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            fs.path, "create", what));
  // HDF5 wants a non-null buffer even for zero elements
  static const double none = 0;
  check(H5Awrite(attr.get(), mem_type, buf != nullptr ? buf : &none), fs.path, "write", what);
}

void Object::setAttribute(const std::string& name, double v) {
  writeAttribute(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nullptr, &v);
}

void Object::setIntAttribute(const std::string& name, long long v) {
  writeAttribute(name, H5T_STD_I64LE, H5T_NATIVE_LLONG, nullptr, &v);
}

void Object::setUIntAttribute(const std::string& name, unsigned long long v) {
  writeAttribute(name, H5T_STD_U64LE, H5T_NATIVE_ULLONG, nullptr, &v);
}

void Object::setAttribute(const std::string& name, bool v) {
  const unsigned char b = v ? 1 : 0;
  writeAttribute(name, H5T_STD_U8LE, H5T_NATIVE_UCHAR, nullptr, &b);
}

void Object::setAttribute(const std::string& name, const char* v) {
  setAttribute(name, std::string(v != nullptr ? v : ""));
}

void Object::setAttribute(const std::string& name, const std::string& v) {
  const std::string what = "attribute " + name + " of " + path_;
  const FileState& fs = writable("write", what);
  if (const std::string bad = textProblem(v); !bad.empty()) fail(fs.path, "write", what, bad);
  const Handle type = vlenUtf8(fs.path, what);
  const char* p = v.c_str();
  writeAttribute(name, type.get(), type.get(), nullptr, &p);
}

void Object::setAttribute(const std::string& name, const std::vector<double>& v) {
  const std::vector<std::size_t> dims{v.size()};
  writeAttribute(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &dims, v.data());
}

void Object::setAttribute(const std::string& name, const std::vector<std::string>& v) {
  const std::string what = "attribute " + name + " of " + path_;
  const FileState& fs = writable("write", what);
  std::vector<const char*> ptrs;
  ptrs.reserve(v.size());
  for (const std::string& s : v) {
    if (const std::string bad = textProblem(s); !bad.empty()) fail(fs.path, "write", what, bad);
    ptrs.push_back(s.c_str());
  }
  const Handle type = vlenUtf8(fs.path, what);
  const std::vector<std::size_t> dims{v.size()};
  writeAttribute(name, type.get(), type.get(), &dims, ptrs.data());
}

bool Object::hasAttribute(const std::string& name) const {
  const std::string what = "attribute " + name + " of " + path_;
  const FileState& fs = live("query", what);
  return check(H5Aexists(id_.get(), name.c_str()), fs.path, "query", what) > 0;
}

Handle Object::openAttribute(const std::string& name) const {
  const std::string what = "attribute " + name + " of " + path_;
  const FileState& fs = live("open", what);
  return Handle(check(H5Aopen(id_.get(), name.c_str(), H5P_DEFAULT), fs.path, "open", what));
}

double Object::readAttributeDouble(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  const Source src{attr.get(), true, file_->path, what};
  return single(readNumbers<double>(src, H5T_NATIVE_DOUBLE, true, nullptr), file_->path, what);
}

long long Object::readAttributeInt(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  const Source src{attr.get(), true, file_->path, what};
  return single(readNumbers<long long>(src, H5T_NATIVE_LLONG, false, nullptr), file_->path, what);
}

bool Object::readAttributeBool(const std::string& name) const {
  return readAttributeInt(name) != 0;
}

std::string Object::readAttributeString(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  return single(readText(Source{attr.get(), true, file_->path, what}), file_->path, what);
}

std::vector<double> Object::readAttributeDoubles(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  return readNumbers<double>(Source{attr.get(), true, file_->path, what}, H5T_NATIVE_DOUBLE, true,
                             nullptr);
}

std::vector<std::string> Object::readAttributeStrings(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  return readText(Source{attr.get(), true, file_->path, what});
}

std::vector<std::string> Object::attributeNames() const {
  const std::string what = "attributes of " + path_;
  const FileState& fs = live("list", what);
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Aiterate2(id_.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collectAttribute, &names), fs.path,
        "list", what);
  return names;
}

// ==== Dataset ====

std::vector<std::size_t> Dataset::dims() const {
  const std::string what = "dataset " + path_;
  const FileState& fs = live("query shape of", what);
  const Handle space(check(H5Dget_space(id_.get()), fs.path, "query shape of", what));
  return spaceDims(space.get(), fs.path, what);
}

std::string Dataset::units() const {
  return hasAttribute("units") ? readAttributeString("units") : std::string();
}

// ==== AppendableDataset ====

AppendableDataset::AppendableDataset(std::shared_ptr<FileState> file,
                                     std::shared_ptr<AppendState> impl) noexcept
    : file_(std::move(file)), impl_(std::move(impl)) {}

AppendableDataset::~AppendableDataset() { detach(); }

AppendableDataset& AppendableDataset::operator=(AppendableDataset&& other) noexcept {
  if (this != &other) {
    detach();
    file_ = std::move(other.file_);
    impl_ = std::move(other.impl_);
  }
  return *this;
}

void AppendableDataset::detach() noexcept {
  if (!impl_ || !file_) return;
  if (file_->open) {
    // write what is buffered now; a failure is raised by commit()
    try {
      flush();
    } catch (const std::exception& e) {
      if (file_->deferred_error.empty()) {
        try {
          file_->deferred_error = e.what();
        } catch (...) {
        }
      }
    }
    auto& list = file_->appendables;
    list.erase(std::remove(list.begin(), list.end(), impl_), list.end());
    impl_->dset.reset();
    impl_->file_space.reset();
  }
  impl_.reset();
  file_.reset();
}

void AppendableDataset::flush() {
  if (!impl_ || !file_) throw IoError("h5: cannot flush appendable dataset: empty object");
  flushRows(*file_, *impl_);
}

void AppendableDataset::append(const double* row) {
  if (!impl_ || !file_) throw IoError("h5: cannot append to appendable dataset: empty object");
  AppendState& a = *impl_;
  if (!file_->open || !a.failure.empty()) flush();  // throws the reason
  std::copy(row, row + a.row_size,
            a.buffer.begin() + static_cast<std::ptrdiff_t>(a.rows_buffered * a.row_size));
  if (++a.rows_buffered == a.chunk_rows) flush();
}

void AppendableDataset::appendRows(const double* rows, std::size_t n) {
  if (!impl_ || !file_) throw IoError("h5: cannot append to appendable dataset: empty object");
  AppendState& a = *impl_;
  if (!file_->open || !a.failure.empty()) flush();  // throws the reason
  // fill the buffer chunk by chunk
  while (n > 0) {
    const hsize_t take = std::min<hsize_t>(n, a.chunk_rows - a.rows_buffered);
    std::copy(rows, rows + take * a.row_size,
              a.buffer.begin() + static_cast<std::ptrdiff_t>(a.rows_buffered * a.row_size));
    rows += take * a.row_size;
    n -= static_cast<std::size_t>(take);
    a.rows_buffered += take;
    if (a.rows_buffered == a.chunk_rows) flush();
  }
}

std::size_t AppendableDataset::rows() const noexcept {
  return impl_ ? static_cast<std::size_t>(impl_->rows_written + impl_->rows_buffered) : 0;
}

std::size_t AppendableDataset::rowSize() const noexcept {
  return impl_ ? static_cast<std::size_t>(impl_->row_size) : 0;
}

const std::string& AppendableDataset::objectPath() const noexcept {
  static const std::string none;
  return impl_ ? impl_->path : none;
}

// ==== Group ====

Group Group::createGroup(const std::string& name) {
  const std::string path = childPath(name);
  const std::string what = "group " + path;
  const FileState& fs = writable("create", what);
  if (exists(name)) fail(fs.path, "create", what, "already exists");
  const Handle lcpl = intermediateLcpl(fs.path, what);
  const Handle gcpl = untimedCpl(H5P_GROUP_CREATE, fs.path, what);
  Handle g(check(H5Gcreate2(id_.get(), name.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), fs.path,
                 "create", what));
  return Group(std::move(g), file_, path);
}

Group Group::openGroup(const std::string& name) const {
  const std::string path = childPath(name);
  const std::string what = "group " + path;
  const FileState& fs = live("open", what);
  Handle g(check(H5Gopen2(id_.get(), name.c_str(), H5P_DEFAULT), fs.path, "open", what));
  return Group(std::move(g), file_, path);
}

bool Group::exists(const std::string& name) const {
  const FileState& fs = live("look up", childPath(name));
  // check each component in turn: H5Lexists fails (rather than answering false) when an
  // intermediate component is missing
  std::string prefix = !name.empty() && name.front() == '/' ? "/" : "";
  bool any = false;
  std::size_t pos = 0;
  while (pos <= name.size()) {
    const std::size_t slash = std::min(name.find('/', pos), name.size());
    const std::string part = name.substr(pos, slash - pos);
    pos = slash + 1;
    if (part.empty()) continue;
    if (!prefix.empty() && prefix.back() != '/') prefix += '/';
    prefix += part;
    any = true;
    if (H5Lexists(id_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
  }
  if (!any) return true;  // "/" or "": this group itself
  // a dangling soft link exists as a link but not as an object
  const htri_t obj = H5Oexists_by_name(id_.get(), prefix.c_str(), H5P_DEFAULT);
  if (obj < 0) failHdf5(fs.path, "look up", childPath(name));
  return obj > 0;
}

std::vector<std::string> Group::childNames() const {
  const std::string what = "members of group " + path_;
  const FileState& fs = live("list", what);
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Literate(id_.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collectLink, &names), fs.path,
        "list", what);
  return names;
}

Dataset Group::openDataset(const std::string& name) const {
  const std::string path = childPath(name);
  const std::string what = "dataset " + path;
  const FileState& fs = live("open", what);
  Handle d(check(H5Dopen2(id_.get(), name.c_str(), H5P_DEFAULT), fs.path, "open", what));
  return Dataset(std::move(d), file_, path);
}

Dataset Group::writeData(const std::string& name, hid_t file_type, hid_t mem_type,
                         const std::vector<std::size_t>* dims, const void* buf,
                         const std::string& units) {
  const std::string path = childPath(name);
  const std::string what = "dataset " + path;
  const FileState& fs = writable("create", what);
  const hsize_t n = dims != nullptr ? elementCount(*dims, fs.path, what) : 1;
  if (n > 0 && buf == nullptr) fail(fs.path, "write", what, "null data pointer");
  const Handle space = makeSpace(dims, fs.path, what);
  const Handle lcpl = intermediateLcpl(fs.path, what);
  const Handle dcpl = untimedCpl(H5P_DATASET_CREATE, fs.path, what);
  Handle d(check(H5Dcreate2(id_.get(), name.c_str(), file_type, space.get(), lcpl.get(), dcpl.get(),
                            H5P_DEFAULT),
                 fs.path, "create", what));
  if (n > 0)
    check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), fs.path, "write", what);
  Dataset ds(std::move(d), file_, path);
  if (!units.empty()) ds.setAttribute("units", units);
  return ds;
}

Dataset Group::writeDataset(const std::string& name, const double* data,
                            const std::vector<std::size_t>& dims, const std::string& units) {
  return writeData(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &dims, data, units);
}

Dataset Group::writeIntegers(const std::string& name, const void* data, std::size_t size,
                             bool is_signed, const std::vector<std::size_t>& dims,
                             const std::string& units) {
  // memory type of the caller's T; stored widened to 64 bits
  hid_t mem = H5I_INVALID_HID;
  switch (size) {
    case 1:
      mem = is_signed ? H5T_NATIVE_INT8 : H5T_NATIVE_UINT8;
      break;
    case 2:
      mem = is_signed ? H5T_NATIVE_INT16 : H5T_NATIVE_UINT16;
      break;
    case 4:
      mem = is_signed ? H5T_NATIVE_INT32 : H5T_NATIVE_UINT32;
      break;
    case 8:
      mem = is_signed ? H5T_NATIVE_INT64 : H5T_NATIVE_UINT64;
      break;
    default:
      fail(file_ ? file_->path : std::string("h5"), "write", "dataset " + childPath(name),
           "unsupported integer size " + std::to_string(size));
  }
  return writeData(name, is_signed ? H5T_STD_I64LE : H5T_STD_U64LE, mem, &dims, data, units);
}

Dataset Group::writeDataset(const std::string& name, const std::vector<std::string>& strings) {
  const std::string what = "dataset " + childPath(name);
  const FileState& fs = writable("create", what);
  std::vector<const char*> ptrs;
  ptrs.reserve(strings.size());
  for (const std::string& s : strings) {
    if (const std::string bad = textProblem(s); !bad.empty()) fail(fs.path, "write", what, bad);
    ptrs.push_back(s.c_str());
  }
  const Handle type = vlenUtf8(fs.path, what);
  const std::vector<std::size_t> dims{strings.size()};
  return writeData(name, type.get(), type.get(), &dims, ptrs.data(), "");
}

Dataset Group::writeString(const std::string& name, const std::string& text) {
  const std::string what = "dataset " + childPath(name);
  const FileState& fs = writable("create", what);
  if (const std::string bad = textProblem(text); !bad.empty()) fail(fs.path, "write", what, bad);
  const Handle type = vlenUtf8(fs.path, what);
  const char* p = text.c_str();
  return writeData(name, type.get(), type.get(), nullptr, &p, "");
}

AppendableDataset Group::createAppendable(const std::string& name,
                                          const std::vector<std::size_t>& row_dims,
                                          const std::string& units, std::size_t chunk_rows,
                                          bool integers) {
  const std::string path = childPath(name);
  const std::string what = "dataset " + path;
  FileState& fs = writable("create", what);
  // sizes: rows of prod(row_dims) doubles, chunks of chunk_rows rows
  if (chunk_rows == 0) fail(fs.path, "create", what, "chunk_rows must be positive");
  for (std::size_t d : row_dims)
    if (d == 0) fail(fs.path, "create", what, "row dimensions must be positive");
  const hsize_t row_size = elementCount(row_dims, fs.path, what);
  if (row_size > std::numeric_limits<hsize_t>::max() / 8 / chunk_rows ||
      row_size * chunk_rows * sizeof(double) >= (hsize_t{1} << 32))
    fail(fs.path, "create", what, "a chunk of chunk_rows rows must be smaller than 4 GiB");

  auto a = std::make_shared<AppendState>();
  a->path = path;
  a->row_size = row_size;
  a->chunk_rows = chunk_rows;
  const std::size_t rank = row_dims.size() + 1;
  a->dims.assign(rank, 0);
  a->maxdims.assign(rank, 0);
  a->start.assign(rank, 0);
  a->count.assign(rank, 0);
  a->maxdims[0] = H5S_UNLIMITED;
  for (std::size_t k = 1; k < rank; ++k) a->dims[k] = a->maxdims[k] = a->count[k] = row_dims[k - 1];
  std::vector<hsize_t> chunk(a->dims);
  chunk[0] = chunk_rows;
  a->buffer.assign(static_cast<std::size_t>(row_size * chunk_rows), 0.0);

  // dataset of shape (0, row_dims...), chunked, growing along the first dimension
  a->file_space.reset(
      check(H5Screate_simple(static_cast<int>(rank), a->dims.data(), a->maxdims.data()), fs.path,
            "create dataspace for", what));
  const hsize_t mem_n = row_size * chunk_rows;
  a->mem_space.reset(
      check(H5Screate_simple(1, &mem_n, nullptr), fs.path, "create dataspace for", what));
  const Handle lcpl = intermediateLcpl(fs.path, what);
  const Handle dcpl = untimedCpl(H5P_DATASET_CREATE, fs.path, what);
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(rank), chunk.data()), fs.path, "set chunking of",
        what);
  a->dset.reset(check(H5Dcreate2(id_.get(), name.c_str(), integers ? H5T_STD_I64LE : H5T_IEEE_F64LE,
                                 a->file_space.get(),
                                 lcpl.get(), dcpl.get(), H5P_DEFAULT),
                      fs.path, "create", what));
  if (!units.empty()) {
    // a second reference to the same dataset, released by `view`
    check(H5Iinc_ref(a->dset.get()), fs.path, "open", what);
    Dataset view(Handle(a->dset.get()), file_, path);
    view.setAttribute("units", units);
  }
  fs.appendables.push_back(a);
  return AppendableDataset(file_, std::move(a));
}

std::vector<double> Group::readDoubles(const std::string& name,
                                       std::vector<std::size_t>* dims) const {
  const Dataset d = openDataset(name);
  const std::string what = "dataset " + d.objectPath();
  return readNumbers<double>(Source{d.id_.get(), false, file_->path, what}, H5T_NATIVE_DOUBLE, true,
                             dims);
}

std::vector<long long> Group::readInts(const std::string& name,
                                       std::vector<std::size_t>* dims) const {
  const Dataset d = openDataset(name);
  const std::string what = "dataset " + d.objectPath();
  return readNumbers<long long>(Source{d.id_.get(), false, file_->path, what}, H5T_NATIVE_LLONG,
                                false, dims);
}

std::string Group::readString(const std::string& name) const {
  const Dataset d = openDataset(name);
  const std::string what = "dataset " + d.objectPath();
  return single(readText(Source{d.id_.get(), false, file_->path, what}), file_->path, what);
}

std::vector<std::string> Group::readStrings(const std::string& name) const {
  const Dataset d = openDataset(name);
  const std::string what = "dataset " + d.objectPath();
  return readText(Source{d.id_.get(), false, file_->path, what});
}

// ==== File ====

File::File(Handle root, std::shared_ptr<FileState> state) noexcept
    : Group(std::move(root), state, "/"), owner_(std::move(state)) {}

File File::create(const std::string& final_path) {
  silenceHdf5();
  auto state = std::make_shared<FileState>();
  state->path = final_path;
  state->temp_path = temporaryPath(final_path);
  state->writable = true;
  const std::string what = "file (temporary " + state->temp_path + ")";
  // strong close: closing the file closes every object in it; formats no newer than 1.8
  const Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), final_path, "create", what));
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), final_path, "create", what);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18), final_path, "create",
        what);
  const Handle fcpl = untimedCpl(H5P_FILE_CREATE, final_path, what);
  // recorded before it exists, so that SIGTERM or SIGINT from here on removes it
  io::registerTemporaryFile(state->temp_path);
  state->file.reset(
      check(H5Fcreate(state->temp_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), final_path,
            "create", what));
  state->open = true;
  Handle root(H5Gopen2(state->file.get(), "/", H5P_DEFAULT));
  if (root.get() < 0) {
    const std::string hdf5 = hdf5Message();
    state->close();
    std::remove(state->temp_path.c_str());
    throw IoError(final_path + ": cannot open root group: " + hdf5);
  }
  return File(std::move(root), std::move(state));
}

File File::openReadOnly(const std::string& path) {
  silenceHdf5();
  auto state = std::make_shared<FileState>();
  state->path = path;
  const Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path, "open", "file"));
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), path, "open", "file");
  state->file.reset(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), path, "open", "file"));
  state->open = true;
  Handle root(H5Gopen2(state->file.get(), "/", H5P_DEFAULT));
  if (root.get() < 0) {
    const std::string hdf5 = hdf5Message();
    state->close();
    throw IoError(path + ": cannot open root group: " + hdf5);
  }
  return File(std::move(root), std::move(state));
}

File::~File() { abandon(); }

File& File::operator=(File&& other) noexcept {
  if (this != &other) {
    abandon();
    Group::operator=(std::move(other));
    owner_ = std::move(other.owner_);
  }
  return *this;
}

void File::abandon() noexcept {
  if (!owner_) return;
  if (owner_->open) {
    owner_->close();
    if (!owner_->temp_path.empty()) std::remove(owner_->temp_path.c_str());
  } else if (!owner_->committed && !owner_->temp_path.empty()) {
    // a failed commit closed the file but did not rename it
    std::remove(owner_->temp_path.c_str());
  }
  if (!owner_->temp_path.empty()) io::unregisterTemporaryFile(owner_->temp_path);
  owner_.reset();
}

void File::commit() {
  if (!owner_)
    throw IoError("h5: cannot commit file: empty object (default-constructed or moved-from)");
  FileState& fs = *owner_;
  if (fs.committed) fail(fs.path, "commit", "file", "already committed");
  if (!fs.open) fail(fs.path, "commit", "file", "file already closed");
  if (!fs.writable) fail(fs.path, "commit", "file", "file is opened read-only");
  // buffered rows first, then any failure a destructor could not report
  for (const auto& a : fs.appendables) flushRows(fs, *a);
  if (!fs.deferred_error.empty()) throw IoError(fs.deferred_error);
  // close everything (strong close), then make the bytes durable and rename
  if (fs.close() < 0) failHdf5(fs.path, "close", "file (temporary " + fs.temp_path + ")");
  const int fd = ::open(fs.temp_path.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    fail(fs.path, "sync", "file (temporary " + fs.temp_path + ")", reason);
  }
  ::close(fd);
  if (std::rename(fs.temp_path.c_str(), fs.path.c_str()) != 0)
    fail(fs.path, "rename", "temporary file " + fs.temp_path, std::strerror(errno));
  fs.committed = true;
  io::unregisterTemporaryFile(fs.temp_path);  // renamed: nothing for a signal handler to remove
  // best effort: make the rename itself durable
  const int dir = ::open(directoryOf(fs.path).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

const std::string& File::path() const noexcept {
  static const std::string none;
  return owner_ ? owner_->path : none;
}

bool File::committed() const noexcept { return owner_ && owner_->committed; }

}  // namespace rnsim::h5
