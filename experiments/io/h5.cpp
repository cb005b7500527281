/// \file h5.cpp
/// The HDF5 C API behind h5.hpp. This is the only file in rnsim that calls HDF5:
/// every call's return code goes through check(), which turns a negative status into an IoError
/// carrying the innermost message of HDF5's error stack.
#include "experiments/io/h5.hpp"

#include "engine/file_kind.hpp"
#include "engine/utf8.hpp"
#include "experiments/io/temp_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

namespace rnsim::h5 {

namespace detail {

/// What the file driver of a written file (see "the file driver" below) found: the first
/// failed write or truncation, raised by commit().
struct WriteRecord {
  bool failed = false;
  std::string message;  // "No space left on device (writing 18824 bytes at offset 0)"
};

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
  // written files: the driver's record of failed writes
  WriteRecord writes;
  // written files: the property lists every group and dataset is created and written with, made
  // once per file (making and closing them for each object was about 8 % of a plan file's time)
  Handle link_cpl;     // creates missing intermediate groups
  Handle group_cpl;    // a 1 KiB local heap for the group's link names
  Handle chunked_cpl;  // chunked (its chunk dimensions set per dataset), made on first use
  Handle transfer;     // type-conversion buffers of kTransferBytes (transferList)
  Handle utf8;         // the variable-length UTF-8 string type (vlenUtf8)
  Handle scalar;       // the dataspace of every single-value attribute

  FileState() = default;
  FileState(const FileState&) = delete;
  FileState& operator=(const FileState&) = delete;
  /// forgets the temporary file for the signal handler (io/temp_files.hpp) whatever happened to it
  ~FileState() {
    if (!temp_path.empty()) io::unregisterTemporaryFile(temp_path);
  }

  /// Marks the file closed, closes every object of the file still open (children first), then
  /// the file; returns the H5Fclose status. Never closes anything twice.
  herr_t close() noexcept;
};

/// State of one appendable dataset, shared by the AppendableDataset and its file's registry.
struct AppendState {
  std::string path;              // dataset path inside the file
  Handle dset;                   // the dataset
  Handle file_space;             // its dataspace, kept at the dataset's extent
  Handle mem_space;              // the buffer as (chunk_rows, row_dims...), the file's rank
  Handle transfer;               // integers: transfer list, conversion buffers sized to the buffer
  std::vector<hsize_t> dims;     // (rank) current extent
  std::vector<hsize_t> maxdims;  // (rank) H5S_UNLIMITED, row_dims...
  std::vector<hsize_t> start;    // (rank) hyperslab of the rows being written
  std::vector<hsize_t> count;    // (rank)
  std::vector<hsize_t> origin;   // (rank) zeros: the buffer's rows start at its first row
  hsize_t row_size = 0;          // doubles per row
  hsize_t chunk_rows = 0;        // rows per chunk = rows in the buffer (fixed: rows in the buffer)
  hsize_t rows_written = 0;      // rows already in the file
  hsize_t rows_buffered = 0;     // rows waiting in buffer
  bool fixed = false;            // createFixedRows: shape (fixed_rows, row_dims...), contiguous
  hsize_t fixed_rows = 0;        // with fixed: the rows declared
  std::unique_ptr<double[]> buffer;  // (chunk_rows * row_size), left uninitialised: only rows appended are written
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
  // one line: some HDF5 messages carry a ctime() date with its newline
  std::string line;
  for (char ch : text) {
    const bool space = ch == '\n' || ch == '\r' || ch == '\t';
    if (space && (line.empty() || line.back() == ' ')) continue;
    line += space ? ' ' : ch;
  }
  return line;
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

// ---- the file driver of written files ----
//
// Files made by File::create are written through this driver: POSIX I/O as HDF5's own sec2
// driver (the same feature flags, so the same bytes), which never lets a failed write leave an
// identifier behind. HDF5 1.10 keeps the identifier of a file whose H5Fclose failed (its last
// flush met a full disk) pointing at the freed file, and so does a failed H5Dclose; its exit
// handler then closes them again and crashes. So: outside a close, a failed write is an error
// for HDF5 (the operation fails, check() throws) and is recorded; after it every write of that
// file fails at once; while a close runs (ClosingScope: Handle::close, FileState::close) a
// failing or later write reports success without writing, so that every close completes and
// frees its identifier. The file is discarded then, and commit() raises the recorded failure.

int g_closing = 0;  // close calls in progress (single-threaded, as the rest of this layer)

struct ClosingScope {
  ClosingScope() noexcept { ++g_closing; }
  ~ClosingScope() { --g_closing; }
  ClosingScope(const ClosingScope&) = delete;
  ClosingScope& operator=(const ClosingScope&) = delete;
};

// test hook (testing::failWritesAfter): writes left before every write fails, -1 when off
std::atomic<long long> g_writes_before_failure{-1};
std::atomic<long long> g_driver_writes{0};

struct DriverInfo {
  detail::WriteRecord* record;
};

struct DriverFile {
  H5FD_t pub;  // first: HDF5 sees only this part (and fills it in after open)
  int fd;
  haddr_t eoa, eof;
  dev_t device;
  ino_t inode;
  detail::WriteRecord* record;
};

constexpr haddr_t kDriverMaxAddr = (haddr_t{1} << 62) - 1;  // off_t's range, as sec2's

void driverError(hid_t minor, const std::string& text) noexcept {
  H5Epush2(H5E_DEFAULT, __FILE__, "rnsim file driver", __LINE__, H5E_ERR_CLS, H5E_VFL, minor, "%s",
           text.c_str());
}

void* driverFaplGet(H5FD_t* file) {
  auto* info = static_cast<DriverInfo*>(std::malloc(sizeof(DriverInfo)));
  if (info != nullptr) info->record = reinterpret_cast<DriverFile*>(file)->record;
  return info;
}
void* driverFaplCopy(const void* old) {
  auto* info = static_cast<DriverInfo*>(std::malloc(sizeof(DriverInfo)));
  if (info != nullptr) std::memcpy(info, old, sizeof(DriverInfo));
  return info;
}
herr_t driverFaplFree(void* info) {
  std::free(info);
  return 0;
}

H5FD_t* driverOpen(const char* name, unsigned flags, hid_t fapl, haddr_t maxaddr) {
  const auto* info = static_cast<const DriverInfo*>(H5Pget_driver_info(fapl));
  if (name == nullptr || info == nullptr || info->record == nullptr || maxaddr == 0 ||
      (maxaddr != HADDR_UNDEF && maxaddr > kDriverMaxAddr)) {
    driverError(H5E_BADVALUE, "invalid arguments to the file driver");
    return nullptr;
  }
  int o = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
  if (flags & H5F_ACC_TRUNC) o |= O_TRUNC;
  if (flags & H5F_ACC_CREAT) o |= O_CREAT;
  if (flags & H5F_ACC_EXCL) o |= O_EXCL;
  const int fd = ::open(name, o | O_CLOEXEC, 0666);
  if (fd < 0) {
    driverError(H5E_CANTOPENFILE, std::strerror(errno));
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    driverError(H5E_CANTOPENFILE, std::strerror(errno));
    ::close(fd);
    return nullptr;
  }
  auto* f = static_cast<DriverFile*>(std::calloc(1, sizeof(DriverFile)));
  if (f == nullptr) {
    driverError(H5E_CANTALLOC, "out of memory");
    ::close(fd);
    return nullptr;
  }
  f->fd = fd;
  f->eof = static_cast<haddr_t>(st.st_size);
  f->device = st.st_dev;
  f->inode = st.st_ino;
  f->record = info->record;
  return &f->pub;
}

/// A failed write or truncation: recorded (the first only); an error outside a close.
herr_t driverFailed(DriverFile* f, const std::string& what) noexcept {
  try {
    if (!f->record->failed) {
      f->record->failed = true;
      f->record->message = what;
    }
  } catch (...) {
    f->record->failed = true;
  }
  if (g_closing > 0) return 0;
  driverError(H5E_WRITEERROR, what);
  return -1;
}

herr_t driverClose(H5FD_t* file) {
  auto* f = reinterpret_cast<DriverFile*>(file);
  const int rc = ::close(f->fd);
  const int err = errno;
  herr_t status = 0;
  if (rc != 0) status = driverFailed(f, std::string(std::strerror(err)) + " (closing the file)");
  std::free(f);
  return status;
}

int driverCmp(const H5FD_t* a, const H5FD_t* b) {
  const auto* f1 = reinterpret_cast<const DriverFile*>(a);
  const auto* f2 = reinterpret_cast<const DriverFile*>(b);
  if (f1->device != f2->device) return f1->device < f2->device ? -1 : 1;
  if (f1->inode != f2->inode) return f1->inode < f2->inode ? -1 : 1;
  return 0;
}

herr_t driverQuery(const H5FD_t*, unsigned long* flags) {
  if (flags != nullptr)
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_POSIX_COMPAT_HANDLE |
             H5FD_FEAT_SUPPORTS_SWMR_IO | H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  return 0;
}

haddr_t driverGetEoa(const H5FD_t* file, H5FD_mem_t) {
  return reinterpret_cast<const DriverFile*>(file)->eoa;
}
herr_t driverSetEoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
  reinterpret_cast<DriverFile*>(file)->eoa = addr;
  return 0;
}
haddr_t driverGetEof(const H5FD_t* file, H5FD_mem_t) {
  return reinterpret_cast<const DriverFile*>(file)->eof;
}
herr_t driverGetHandle(H5FD_t* file, hid_t, void** handle) {
  if (handle == nullptr) return -1;
  *handle = &reinterpret_cast<DriverFile*>(file)->fd;
  return 0;
}

bool outOfRange(const DriverFile* f, haddr_t addr, std::size_t size) {
  return addr == HADDR_UNDEF || addr > kDriverMaxAddr || size > kDriverMaxAddr - addr ||
         addr + size > f->eoa;
}

herr_t driverRead(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, std::size_t size, void* buf) {
  auto* f = reinterpret_cast<DriverFile*>(file);
  if (outOfRange(f, addr, size)) {
    driverError(H5E_OVERFLOW, "read beyond the end of the allocated file");
    return -1;
  }
  auto* p = static_cast<unsigned char*>(buf);
  while (size > 0) {
    const ssize_t n = ::pread(f->fd, p, std::min<std::size_t>(size, std::size_t{1} << 30),
                              static_cast<off_t>(addr));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      driverError(H5E_READERROR, std::strerror(errno));
      return -1;
    }
    if (n == 0) {  // beyond the end of the file: zeros, as sec2
      std::memset(p, 0, size);
      break;
    }
    p += n;
    addr += static_cast<haddr_t>(n);
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

herr_t driverWrite(H5FD_t* file, H5FD_mem_t, hid_t, haddr_t addr, std::size_t size, const void* buf) {
  auto* f = reinterpret_cast<DriverFile*>(file);
  g_driver_writes.fetch_add(1);
  if (f->record->failed) {
    if (g_closing > 0) return 0;
    driverError(H5E_WRITEERROR, "an earlier write failed: " + f->record->message);
    return -1;
  }
  if (outOfRange(f, addr, size)) {
    driverError(H5E_OVERFLOW, "write beyond the end of the allocated file");
    return -1;
  }
  auto where = [&](int err) {
    return std::string(std::strerror(err)) + " (writing " + std::to_string(size) + " bytes at offset " +
           std::to_string(addr) + ")";
  };
  // the test hook: a disk that is full after this many writes
  long long left = g_writes_before_failure.load();
  while (left >= 0 && !g_writes_before_failure.compare_exchange_weak(left, left > 0 ? left - 1 : 0)) {
  }
  if (left == 0) return driverFailed(f, where(ENOSPC));
  const auto* p = static_cast<const unsigned char*>(buf);
  haddr_t at = addr;
  std::size_t rest = size;
  while (rest > 0) {
    const ssize_t n = ::pwrite(f->fd, p, std::min<std::size_t>(rest, std::size_t{1} << 30),
                               static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return driverFailed(f, where(n < 0 ? errno : ENOSPC));
    p += n;
    at += static_cast<haddr_t>(n);
    rest -= static_cast<std::size_t>(n);
  }
  f->eof = std::max(f->eof, addr + size);
  return 0;
}

herr_t driverTruncate(H5FD_t* file, hid_t, hbool_t) {
  auto* f = reinterpret_cast<DriverFile*>(file);
  if (f->eoa == f->eof) return 0;
  if (f->record->failed) return g_closing > 0 ? 0 : -1;
  if (::ftruncate(f->fd, static_cast<off_t>(f->eoa)) != 0)
    return driverFailed(f, std::string(std::strerror(errno)) + " (setting the file's size to " +
                               std::to_string(f->eoa) + " bytes)");
  f->eof = f->eoa;
  return 0;
}

H5FD_class_t makeDriverClass() {
  H5FD_class_t c{};
#if H5_VERSION_GE(1, 13, 0)
  c.version = H5FD_CLASS_VERSION;
  c.value = static_cast<H5FD_class_value_t>(0x1A5);  // the range of user drivers, 256..511
#endif
  c.name = "rnsim_posix";
  c.maxaddr = kDriverMaxAddr;
  c.fc_degree = H5F_CLOSE_WEAK;
  c.fapl_size = sizeof(DriverInfo);
  c.fapl_get = driverFaplGet;
  c.fapl_copy = driverFaplCopy;
  c.fapl_free = driverFaplFree;
  c.open = driverOpen;
  c.close = driverClose;
  c.cmp = driverCmp;
  c.query = driverQuery;
  c.get_eoa = driverGetEoa;
  c.set_eoa = driverSetEoa;
  c.get_eof = driverGetEof;
  c.get_handle = driverGetHandle;
  c.read = driverRead;
  c.write = driverWrite;
  c.truncate = driverTruncate;
  const H5FD_mem_t map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;
  std::copy(map, map + H5FD_MEM_NTYPES, c.fl_map);
  return c;
}

/// The driver's identifier, registered on first use (again if the library was closed since).
hid_t driverId(const std::string& file, const std::string& object) {
  static const H5FD_class_t cls = makeDriverClass();
  static hid_t id = H5I_INVALID_HID;
  if (id < 0 || H5Iis_valid(id) <= 0) id = check(H5FDregister(&cls), file, "register the file driver for", object);
  return id;
}

// ---- strings ----

/// Empty when `s` is valid UTF-8 without NUL, otherwise what is wrong with it.
std::string textProblem(const std::string& s) {
  const Utf8Problem bad = utf8Problem(s);
  if (!bad) return {};
  return (bad.nul ? "string contains NUL at byte " : "string is not valid UTF-8 at byte ") + std::to_string(bad.at);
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

/// The type-conversion buffer of a written file's dataset writes: 256 elements of the largest
/// type rnsim writes (a variable-length string: a pointer in memory, 16 bytes in the file).
constexpr std::size_t kTransferBytes = 4096;

/// Whether native numbers are little-endian, as the file's (H5T_IEEE_F64LE, H5T_STD_I64LE).
constexpr bool kLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

/// Transfer list whose type-conversion buffers hold `bytes` (at least kTransferBytes, at most
/// HDF5's default of 1 MiB). HDF5 1.10 allocates and zeroes two buffers of the default size for
/// every H5Dwrite that converts (a variable-length string, a double stored as int64): 2 MiB
/// zeroed for a dozen joint names was most of the time a plan file took to write
/// (bench/bench_plan_file.cpp). The size only sets how many elements one conversion pass takes;
/// the bytes written are the same.
Handle transferList(std::size_t bytes, const std::string& file, const std::string& object) {
  bytes = std::clamp<std::size_t>(bytes, kTransferBytes, std::size_t{1} << 20);
  Handle dxpl(check(H5Pcreate(H5P_DATASET_XFER), file, "create property list for", object));
  check(H5Pset_buffer(dxpl.get(), bytes, nullptr, nullptr), file, "create property list for", object);
  return dxpl;
}

/// A creation list of class `cls` with HDF5's defaults, to be changed by the caller.
Handle creationList(hid_t cls, const std::string& file, const std::string& object) {
  return Handle(check(H5Pcreate(cls), file, "create property list for", object));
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
constexpr hssize_t kMaxAttributeElements = 1000000;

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
  /// Throws unless the file holds the data of n elements of `type` (datasets only; attribute
  /// data is stored with the attribute): without filters the storage holds every byte, with
  /// them (compression) at most deflate's ratio of 1032:1 (plus a margin) is believed.
  void checkStored(hid_t type, hssize_t n) const {
    if (n <= 0) return;
    if (attribute) {
      // an attribute's data lives in its object header, where HDF5 derives its size from the
      // shape: nothing to compare with. rnsim writes none with more than a few thousand elements
      // (joints, names); a damaged shape declaring millions made the read loop for minutes
      if (n > kMaxAttributeElements)
        fail(file, "read", object,
             "its shape declares " + std::to_string(n) + " elements, more than any attribute rnsim writes (" +
                 std::to_string(kMaxAttributeElements) + "): a damaged file");
      return;
    }
    const std::size_t size = H5Tget_size(type);
    if (size == 0) fail(file, "read", object, "element type of size 0");
    const hsize_t storage = H5Dget_storage_size(id);
    const Handle dcpl(check(H5Dget_create_plist(id), file, "query layout of", object));
    const int filters = check(H5Pget_nfilters(dcpl.get()), file, "query layout of", object);
    const double declared = static_cast<double>(n) * static_cast<double>(size);
    const double held = static_cast<double>(storage);
    const double limit = filters > 0 ? 1032.0 * held + 65536.0 : held;
    if (declared > limit)
      fail(file, "read", object,
           "its shape declares " + std::to_string(n) + " elements (" + std::to_string(static_cast<unsigned long long>(declared)) +
               " bytes) but the file holds " + std::to_string(storage) +
               " bytes of data for it (a damaged or truncated file)");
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
  src.checkStored(type.get(), n);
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
  src.checkStored(type.get(), n);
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

/// What is wrong with the global heap collections of the HDF5 file at `path` (the blocks that hold
/// variable-length strings), "" when nothing is. HDF5 1.10 decodes a collection trusting its
/// sizes: a damaged one sends it into an endless loop or out of bounds (a hang or a crash while
/// a string is read). So every collection ("GCOL", version 1, three zero bytes) is walked here
/// first the way HDF5 walks it, with every size checked: the collection within the file, each
/// object (16-byte header, then its data padded to 8 bytes) within the collection, ending
/// exactly at its end. `length_size` is the file's size of lengths (H5Pget_sizes).
std::string globalHeapProblem(const std::string& path, std::size_t length_size) {
  if (length_size == 0 || length_size > 8) return "";  // not a layout this check knows
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";  // HDF5 opened it: let its own reads report what fails
  struct Fd {
    int fd;
    ~Fd() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return "";
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  auto readAt = [&](std::uint64_t at, std::size_t n, unsigned char* out) {
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::pread(fd, out + got, n - got, static_cast<off_t>(at + got));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      got += static_cast<std::size_t>(r);
    }
    return true;
  };
  auto decode = [&](const unsigned char* p, std::size_t n) {
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(p[k]) << (8 * k);
    return v;
  };
  const std::size_t header = (8 + length_size + 7) / 8 * 8;   // signature, version, reserved, size
  const std::size_t object_header = 8 + length_size;          // index, refcount, reserved, size
  // the collections: every "GCOL" of version 1 with three zero bytes (8 fixed bytes: data that
  // happens to look so has odds of 2^-64 per position)
  std::vector<std::uint64_t> found;
  {
    std::vector<unsigned char> block(std::size_t{1} << 22);
    std::uint64_t at = 0;
    while (at < file_size) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), file_size - at));
      if (!readAt(at, n, block.data())) return "";
      for (std::size_t i = 0; i + 8 <= n; ++i)
        if (block[i] == 'G' && std::memcmp(&block[i], "GCOL\x01\0\0\0", 8) == 0) found.push_back(at + i);
      if (n < 8 || at + n >= file_size) break;
      at += n - 7;  // overlap: a signature across two blocks
    }
  }
  std::vector<unsigned char> heap;
  for (const std::uint64_t at : found) {
    const std::string where = "the global heap collection at byte " + std::to_string(at);
    unsigned char h[16] = {};
    if (at + header > file_size || !readAt(at, header, h)) return where + " is cut off";
    const std::uint64_t size = decode(h + 8, length_size);
    if (size < header || size > file_size - at)
      return where + " claims " + std::to_string(size) + " bytes (the file has " + std::to_string(file_size - at) +
             " from there)";
    heap.resize(static_cast<std::size_t>(size));
    if (!readAt(at, heap.size(), heap.data())) return where + " cannot be read";
    std::uint64_t p = header;
    while (p < size) {
      if (p + object_header > size) break;  // a tail too small for an object: free space
      const unsigned idx = static_cast<unsigned>(decode(&heap[p], 2));
      const std::uint64_t len = decode(&heap[p + 8], length_size);
      std::uint64_t need = 0;
      if (idx > 0) {
        if (len > size) return where + ": object " + std::to_string(idx) + " claims " + std::to_string(len) + " bytes";
        need = object_header + (len + 7) / 8 * 8;
      } else {
        need = len;  // the free space, its header included
      }
      if (need < object_header || need > size - p)
        return where + ": the object at byte " + std::to_string(at + p) + " claims " + std::to_string(len) +
               " bytes, beyond the collection's end";
      p += need;
    }
  }
  return "";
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

/// The transfer list of a's writes: doubles are stored as they are in memory, so HDF5 allocates
/// no conversion buffers for them and the default list serves.
hid_t transferOf(const AppendState& a) { return a.transfer.get() >= 0 ? a.transfer.get() : H5P_DEFAULT; }

/// The link creation list for `name`: missing intermediate groups are created only for a path
/// with a '/'; a plain name needs none, and the default list spares HDF5 reading properties of ours.
hid_t linkListFor(const FileState& fs, const std::string& name) {
  return name.find('/') == std::string::npos ? H5P_DEFAULT : fs.link_cpl.get();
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
    if (a.fixed && a.rows_written == 0 && a.rows_buffered == a.fixed_rows) {
      // the whole dataset from a buffer of its shape
      check(H5Dwrite(a.dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, transferOf(a), a.buffer.get()),
            fs.path, "write rows of dataset", a.path);
      a.rows_written = a.rows_buffered;
      a.rows_buffered = 0;
      return;
    }
    if (!a.fixed) {
      a.dims[0] = a.rows_written + a.rows_buffered;
      check(H5Dset_extent(a.dset.get(), a.dims.data()), fs.path, "extend dataset", a.path);
      check(H5Sset_extent_simple(a.file_space.get(), static_cast<int>(a.dims.size()), a.dims.data(),
                                 a.maxdims.data()),
            fs.path, "extend dataspace of", a.path);
    }
    a.start[0] = a.rows_written;
    a.count[0] = a.rows_buffered;
    check(H5Sselect_hyperslab(a.file_space.get(), H5S_SELECT_SET, a.start.data(), nullptr,
                              a.count.data(), nullptr),
          fs.path, "select rows of", a.path);
    // the buffer's selection has the shape of the file's (HDF5 1.10 maps a selection of another
    // shape onto the chunks element by element: most of a plan file's writing time)
    check(H5Sselect_hyperslab(a.mem_space.get(), H5S_SELECT_SET, a.origin.data(), nullptr,
                              a.count.data(), nullptr),
          fs.path, "select buffer of", a.path);
    check(H5Dwrite(a.dset.get(), H5T_NATIVE_DOUBLE, a.mem_space.get(), a.file_space.get(),
                   transferOf(a), a.buffer.get()),
          fs.path, "write rows of dataset", a.path);
  } catch (const IoError& e) {
    a.failure = e.what();
    throw;
  }
  a.rows_written += a.rows_buffered;
  a.rows_buffered = 0;
}

/// With createFixedRows, "" when every declared row was appended, else what is missing.
std::string missingRows(const AppendState& a) {
  const hsize_t got = a.rows_written + a.rows_buffered;
  if (!a.fixed || got == a.fixed_rows) return {};
  return "only " + std::to_string(got) + " of its " + std::to_string(a.fixed_rows) + " rows were appended";
}

/// With createFixedRows, throws unless n more rows fit in the declared number.
[[noreturn]] void tooManyRows(const FileState& fs, const AppendState& a) {
  fail(fs.path, "append to", "dataset " + a.path,
       "more rows than the " + std::to_string(a.fixed_rows) + " it was created with");
}
inline void checkRowsFit(const FileState& fs, const AppendState& a, hsize_t n) {
  if (a.fixed && n > a.fixed_rows - (a.rows_written + a.rows_buffered)) tooManyRows(fs, a);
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
  // forgotten first: a failed close is never retried (HDF5 may have freed the object anyway)
  const hid_t id = release();
  if (id < 0) return 0;
  // one query for both "still open?" and "which close?": H5Iget_type answers H5I_BADID, without
  // an error, for an identifier HDF5 already freed (an object closed with its file,
  // H5F_CLOSE_STRONG). (Asking H5Iis_valid first was one more API call per close.)
  const H5I_type_t kind = H5Iget_type(id);
  if (kind == H5I_BADID) return 0;
  const ClosingScope closing;  // a close always completes (see "the file driver")
  // the matching close for each kind of identifier
  switch (kind) {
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
  const ClosingScope closing;
  // children before the file: the appendable datasets, then whatever else of the file is still
  // open (groups and datasets held by Group and Dataset objects, which forget their identifiers
  // once the file is closed); each identifier closed once, by its owner or here
  for (auto& a : appendables) a->dset.close();
  appendables.clear();
  if (file.get() >= 0 && H5Iis_valid(file.get()) > 0) {
    const unsigned kinds = H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR | H5F_OBJ_LOCAL;
    const ssize_t n = H5Fget_obj_count(file.get(), kinds);
    if (n > 0) {
      std::vector<hid_t> ids(static_cast<std::size_t>(n));
      const ssize_t got = H5Fget_obj_ids(file.get(), kinds, ids.size(), ids.data());
      for (ssize_t k = 0; k < got; ++k) {
        // an identifier may carry several references (H5Iinc_ref): one close each
        for (int r = H5Iget_ref(ids[static_cast<std::size_t>(k)]); r > 0; --r)
          if (Handle(ids[static_cast<std::size_t>(k)]).close() < 0) break;
      }
    }
    H5Eclear2(H5E_DEFAULT);
  }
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
  // single values share the file's scalar dataspace (making and closing one per attribute was
  // about a tenth of an attribute's cost)
  const bool single = dims == nullptr || dims->empty();
  const Handle own_space = single ? Handle() : makeSpace(dims, fs.path, what);
  const hid_t space = single ? fs.scalar.get() : own_space.get();
  // replace an attribute of the same name (asked only when creating fails: most attributes are
  // new, and the question costs a walk of the object's header)
  Handle attr(H5Acreate2(id_.get(), name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (attr.get() < 0) {
    const std::string create_error = hdf5Message();
    if (check(H5Aexists(id_.get(), name.c_str()), fs.path, "query", what) <= 0)
      fail(fs.path, "create", what, create_error);
    check(H5Adelete(id_.get(), name.c_str()), fs.path, "replace", what);
    attr.reset(check(H5Acreate2(id_.get(), name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                     fs.path, "create", what));
  }
  // HDF5 wants a non-null buffer even for zero elements
  static const double none = 0;
  check(H5Awrite(attr.get(), mem_type, buf != nullptr ? buf : &none), fs.path, "write", what);
  // written, so the file is open and the identifier valid: closed without Handle::close's query
  const ClosingScope closing;
  H5Aclose(attr.release());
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
  const hid_t type = fs.utf8.get();
  const char* p = v.c_str();
  writeAttribute(name, type, type, nullptr, &p);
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
  const hid_t type = fs.utf8.get();
  const std::vector<std::size_t> dims{v.size()};
  writeAttribute(name, type, type, &dims, ptrs.data());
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

namespace {
TypeClass classOf(hid_t type, const std::string& file, const std::string& object) {
  const H5T_class_t cls = H5Tget_class(type);
  check(static_cast<int>(cls), file, "query type of", object);
  switch (cls) {
    case H5T_INTEGER: return TypeClass::Integer;
    case H5T_FLOAT: return TypeClass::Float;
    case H5T_STRING: return TypeClass::String;
    default: return TypeClass::Other;
  }
}
}  // namespace

const char* toString(TypeClass c) noexcept {
  switch (c) {
    case TypeClass::Integer: return "integer";
    case TypeClass::Float: return "floating-point";
    case TypeClass::String: return "string";
    case TypeClass::Other: break;
  }
  return "other";
}

TypeClass Object::attributeTypeClass(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  const Source src{attr.get(), true, file_->path, what};
  return classOf(src.type().get(), file_->path, what);
}

std::vector<std::size_t> Object::attributeDims(const std::string& name) const {
  const Handle attr = openAttribute(name);
  const std::string what = "attribute " + name + " of " + path_;
  const Source src{attr.get(), true, file_->path, what};
  return spaceDims(src.space().get(), file_->path, what);
}

// ==== Dataset ====

TypeClass Dataset::typeClass() const {
  const std::string what = "dataset " + path_;
  const FileState& fs = live("query type of", what);
  const Handle type(check(H5Dget_type(id_.get()), fs.path, "query type of", what));
  return classOf(type.get(), fs.path, what);
}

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
      const std::string missing = missingRows(*impl_);
      if (!missing.empty() && file_->deferred_error.empty())
        file_->deferred_error = file_->path + ": cannot write dataset " + impl_->path + ": " + missing;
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
  checkRowsFit(*file_, a, 1);
  std::copy(row, row + a.row_size,
            a.buffer.get() + a.rows_buffered * a.row_size);
  if (++a.rows_buffered == a.chunk_rows) flush();
}

void AppendableDataset::appendRows(const double* rows, std::size_t n) {
  if (!impl_ || !file_) throw IoError("h5: cannot append to appendable dataset: empty object");
  AppendState& a = *impl_;
  if (!file_->open || !a.failure.empty()) flush();  // throws the reason
  checkRowsFit(*file_, a, n);
  // fill the buffer chunk by chunk
  while (n > 0) {
    const hsize_t take = std::min<hsize_t>(n, a.chunk_rows - a.rows_buffered);
    std::copy(rows, rows + take * a.row_size,
              a.buffer.get() + a.rows_buffered * a.row_size);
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
  Handle g(check(H5Gcreate2(id_.get(), name.c_str(), linkListFor(fs, name), fs.group_cpl.get(), H5P_DEFAULT),
                 fs.path, "create", what));
  return Group(std::move(g), file_, path);
}

void Group::copyGroup(const Group& source, const std::string& name) {
  const std::string path = childPath(name);
  const std::string what = "group " + path;
  const FileState& fs = writable("copy", what);
  source.live("copy from", "group " + source.objectPath());
  if (exists(name)) fail(fs.path, "copy", what, "already exists");
  check(H5Ocopy(source.id_.get(), ".", id_.get(), name.c_str(), H5P_DEFAULT, fs.link_cpl.get()), fs.path, "copy", what);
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

ObjectKind Group::kindOf(const std::string& name) const {
  if (!exists(name)) return ObjectKind::None;
  const std::string what = "object " + childPath(name);
  const FileState& fs = live("open", what);
  const Handle o(check(H5Oopen(id_.get(), name.c_str(), H5P_DEFAULT), fs.path, "open", what));
  switch (H5Iget_type(o.get())) {
    case H5I_GROUP: return ObjectKind::Group;
    case H5I_DATASET: return ObjectKind::Dataset;
    default: return ObjectKind::Other;
  }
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

Dataset Group::writeData(const std::string& name, hid_t file_type, hid_t mem_type, bool converts,
                         const std::vector<std::size_t>* dims, const void* buf, const std::string& units) {
  const std::string path = childPath(name);
  const std::string what = "dataset " + path;
  const FileState& fs = writable("create", what);
  const hsize_t n = dims != nullptr ? elementCount(*dims, fs.path, what) : 1;
  if (n > 0 && buf == nullptr) fail(fs.path, "write", what, "null data pointer");
  const Handle space = makeSpace(dims, fs.path, what);
  // HDF5's default creation list (contiguous, object times recorded): HDF5 copies any other list
  // into each dataset it creates, a tenth of a plan file's instructions (bench/README.md)
  Handle d(check(H5Dcreate2(id_.get(), name.c_str(), file_type, space.get(), linkListFor(fs, name),
                            H5P_DEFAULT, H5P_DEFAULT),
                 fs.path, "create", what));
  // a conversion (a variable-length string, a narrower integer) gets the small conversion buffers
  // of fs.transfer; the same bytes in memory and file (doubles, 64-bit integers) need none, and
  // the default list spares HDF5 reading properties of ours
  // (a variable-length string is converted even to its own type: memory pointers to heap objects)
  const hid_t dxpl = converts ? fs.transfer.get() : H5P_DEFAULT;
  if (n > 0) check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, dxpl, buf), fs.path, "write", what);
  Dataset ds(std::move(d), file_, path);
  if (!units.empty()) ds.setAttribute("units", units);
  return ds;
}

Dataset Group::writeDataset(const std::string& name, const double* data,
                            const std::vector<std::size_t>& dims, const std::string& units) {
  static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559, "doubles are IEEE binary64");
  // on a little-endian machine the bytes in memory are the bytes in the file: no conversion
  return writeData(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, !kLittleEndian, &dims, data, units);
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
  // converted unless already 64-bit (of the same signedness) on a little-endian machine
  return writeData(name, is_signed ? H5T_STD_I64LE : H5T_STD_U64LE, mem, size != 8 || !kLittleEndian, &dims,
                   data, units);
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
  const hid_t type = fs.utf8.get();
  const std::vector<std::size_t> dims{strings.size()};
  // a variable-length string: 16 bytes in the file, converted even to its own type
  return writeData(name, type, type, true, &dims, ptrs.data(), "");
}

Dataset Group::writeString(const std::string& name, const std::string& text) {
  const std::string what = "dataset " + childPath(name);
  const FileState& fs = writable("create", what);
  if (const std::string bad = textProblem(text); !bad.empty()) fail(fs.path, "write", what, bad);
  const hid_t type = fs.utf8.get();
  const char* p = text.c_str();
  return writeData(name, type, type, true, nullptr, &p, "");
}

AppendableDataset Group::createAppendable(const std::string& name,
                                          const std::vector<std::size_t>& row_dims,
                                          const std::string& units, std::size_t chunk_rows,
                                          bool integers) {
  return createRows(name, row_dims, units, chunk_rows, integers, -1);
}

AppendableDataset Group::createFixedRows(const std::string& name, const std::vector<std::size_t>& row_dims,
                                         std::size_t rows, const std::string& units, bool integers) {
  if (rows > static_cast<std::size_t>(std::numeric_limits<long long>::max()))
    fail(file_ ? file_->path : std::string("h5"), "create", "dataset " + childPath(name), "too many rows");
  return createRows(name, row_dims, units, 0, integers, static_cast<long long>(rows));
}

AppendableDataset Group::createRows(const std::string& name, const std::vector<std::size_t>& row_dims,
                                    const std::string& units, std::size_t chunk_rows, bool integers,
                                    long long fixed_rows) {
  const std::string path = childPath(name);
  const std::string what = "dataset " + path;
  FileState& fs = writable("create", what);
  const bool fixed = fixed_rows >= 0;
  // sizes: rows of prod(row_dims) doubles, chunks (fixed: the buffer) of chunk_rows rows
  for (std::size_t d : row_dims)
    if (d == 0) fail(fs.path, "create", what, "row dimensions must be positive");
  const hsize_t row_size = elementCount(row_dims, fs.path, what);
  if (fixed) {
    const hsize_t fit = std::max<hsize_t>(1, kFixedRowsBufferBytes / sizeof(double) / row_size);
    chunk_rows = static_cast<std::size_t>(std::clamp<hsize_t>(static_cast<hsize_t>(fixed_rows), 1, fit));
  }
  if (chunk_rows == 0) fail(fs.path, "create", what, "chunk_rows must be positive");
  if (row_size > std::numeric_limits<hsize_t>::max() / 8 / chunk_rows ||
      row_size * chunk_rows * sizeof(double) >= (hsize_t{1} << 32))
    fail(fs.path, "create", what, "a chunk of chunk_rows rows must be smaller than 4 GiB");

  auto a = std::make_shared<AppendState>();
  a->path = path;
  a->row_size = row_size;
  a->chunk_rows = chunk_rows;
  a->fixed = fixed;
  a->fixed_rows = fixed ? static_cast<hsize_t>(fixed_rows) : 0;
  const std::size_t rank = row_dims.size() + 1;
  a->dims.assign(rank, 0);
  a->maxdims.assign(rank, 0);
  a->start.assign(rank, 0);
  a->count.assign(rank, 0);
  a->origin.assign(rank, 0);
  a->dims[0] = a->fixed_rows;
  a->maxdims[0] = fixed ? a->fixed_rows : H5S_UNLIMITED;
  for (std::size_t k = 1; k < rank; ++k) a->dims[k] = a->maxdims[k] = a->count[k] = row_dims[k - 1];
  std::vector<hsize_t> chunk(a->dims);
  chunk[0] = chunk_rows;
  a->buffer.reset(new double[static_cast<std::size_t>(row_size * chunk_rows)]);

  // appendable: shape (0, row_dims...), chunked, growing along the first dimension; fixed:
  // shape (fixed_rows, row_dims...), contiguous
  a->file_space.reset(
      check(H5Screate_simple(static_cast<int>(rank), a->dims.data(), a->maxdims.data()), fs.path,
            "create dataspace for", what));
  a->mem_space.reset(check(H5Screate_simple(static_cast<int>(rank), chunk.data(), nullptr), fs.path,
                           "create dataspace for", what));
  const hid_t file_type = integers ? H5T_STD_I64LE : H5T_IEEE_F64LE;
  if (integers)
    a->transfer = transferList(static_cast<std::size_t>(row_size * chunk_rows * sizeof(double)), fs.path, what);
  // fixed: contiguous with HDF5's default list (as Group::writeDataset); appendable: chunked
  hid_t dcpl = H5P_DEFAULT;
  if (!fixed) {
    if (fs.chunked_cpl.get() < 0) fs.chunked_cpl = creationList(H5P_DATASET_CREATE, fs.path, what);
    check(H5Pset_chunk(fs.chunked_cpl.get(), static_cast<int>(rank), chunk.data()), fs.path, "set chunking of", what);
    dcpl = fs.chunked_cpl.get();
  }
  a->dset.reset(check(H5Dcreate2(id_.get(), name.c_str(), file_type, a->file_space.get(), linkListFor(fs, name),
                                 dcpl, H5P_DEFAULT),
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
  // written through the file driver above (failed writes recorded in state->writes); strong
  // close: closing the file closes every object in it; formats no newer than 1.8
  const Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), final_path, "create", what));
  const DriverInfo info{&state->writes};
  check(H5Pset_driver(fapl.get(), driverId(final_path, what), &info), final_path, "create", what);
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), final_path, "create", what);
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18), final_path, "create",
        what);
  // no sieve buffer: each dataset write goes to the file at once, rather than being copied into
  // a 64 KiB buffer first and written when the dataset closes (the same bytes; fewer copies)
  check(H5Pset_sieve_buf_size(fapl.get(), 0), final_path, "create", what);
  // metadata and small raw data (small datasets, the held rows' contiguous series, the
  // global heap of strings) taken from 64 KiB blocks instead of HDF5's 2 KiB: fewer aggregator
  // extensions for the ~200 objects of a plan file (about 1 % of its instructions; the same
  // objects, the file about 1 KB larger)
  check(H5Pset_meta_block_size(fapl.get(), 65536), final_path, "create", what);
  check(H5Pset_small_data_block_size(fapl.get(), 65536), final_path, "create", what);
  const Handle fcpl = creationList(H5P_FILE_CREATE, final_path, what);
  state->link_cpl = intermediateLcpl(final_path, what);
  state->group_cpl = creationList(H5P_GROUP_CREATE, final_path, what);
  check(H5Pset_local_heap_size_hint(state->group_cpl.get(), 1024), final_path, "create", what);
  check(H5Pset_local_heap_size_hint(fcpl.get(), 1024), final_path, "create", what);
  state->transfer = transferList(kTransferBytes, final_path, what);
  state->utf8 = vlenUtf8(final_path, what);
  state->scalar.reset(check(H5Screate(H5S_SCALAR), final_path, "create dataspace for", what));
  // recorded before it exists, so that SIGTERM or SIGINT from here on removes it
  io::registerTemporaryFile(state->temp_path);
  const hid_t id = H5Fcreate(state->temp_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (id < 0) {
    const std::string hdf5 = hdf5Message();
    std::remove(state->temp_path.c_str());  // the driver may have made it before HDF5 failed
    throw IoError(final_path + ": cannot create " + what + ": " + hdf5);
  }
  state->file.reset(id);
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
  requireRegularFile<IoError>(path);  // a FIFO would block HDF5's open
  silenceHdf5();
  auto state = std::make_shared<FileState>();
  state->path = path;
  const Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path, "open", "file"));
  check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), path, "open", "file");
  state->file.reset(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), path, "open", "file"));
  state->open = true;
  {
    // a damaged global heap would hang or crash HDF5 when a string is read: refused now
    std::size_t length_size = 0;
    const Handle fcpl(H5Fget_create_plist(state->file.get()));
    if (fcpl.get() < 0 || H5Pget_sizes(fcpl.get(), nullptr, &length_size) < 0) length_size = 0;
    H5Eclear2(H5E_DEFAULT);
    if (const std::string problem = globalHeapProblem(path, length_size); !problem.empty()) {
      state->close();
      throw IoError(path + ": damaged file: " + problem);
    }
  }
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
  for (const auto& a : fs.appendables) {
    flushRows(fs, *a);
    if (const std::string missing = missingRows(*a); !missing.empty())
      fail(fs.path, "write", "dataset " + a->path, missing);
  }
  if (!fs.deferred_error.empty()) throw IoError(fs.deferred_error);
  // close everything (children, then the file), then make the bytes durable and rename; a write
  // that failed during the close (the last metadata flush) is in fs.writes
  if (fs.close() < 0) failHdf5(fs.path, "close", "file (temporary " + fs.temp_path + ")");
  if (fs.writes.failed)
    fail(fs.path, "write", "file (temporary " + fs.temp_path + ")", fs.writes.message);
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

// ==== test hooks ====

void testing::failWritesAfter(long long writes) noexcept {
  g_writes_before_failure.store(writes < 0 ? -1 : writes);
}

long long testing::driverWrites() noexcept { return g_driver_writes.load(); }

}  // namespace rnsim::h5
