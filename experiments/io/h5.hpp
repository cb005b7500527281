#pragma once
/// \file h5.hpp
/// The one HDF5 layer of rnsim: RAII owners over the HDF5 C API for writing the
/// engine's results and reading them back. Every HDF5 C return code is checked here and nowhere
/// else; a failure throws rnsim::IoError with a one-line message naming the file, the object and
/// the innermost HDF5 error, e.g.
///   "out.h5: cannot create dataset /trajectory/time: name already exists (Links; ...)".
///
/// Files are written the safe way: File::create() writes to a temporary file next to the final
/// one ("<final>.part-<pid>-<n>") and File::commit() flushes, closes and renames it atomically. A
/// File destroyed without commit() removes its temporary file, so a half-written result never
/// appears under the final name, and an older file of that name survives an abandoned write.
///
/// A failed write (a full disk: "No space left on device") throws IoError from the operation
/// that met it, or from commit() when it came with the final flush; the temporary file is then
/// removed at destruction like any abandoned one. Every HDF5 identifier of the file is closed
/// exactly once on that path too (children before the file): files are written through a POSIX
/// file driver of this layer that records the failure and lets the closes complete, since HDF5
/// 1.10 keeps a half-freed identifier after a failed H5Fclose and crashes at exit closing it.
///
/// File format: the library version bounds are (H5F_LIBVER_EARLIEST, H5F_LIBVER_V18): every
/// object uses the oldest format that can hold it and never anything newer than HDF5 1.8, so
/// h5py 3.x, MATLAB, h5dump and HDF5 >= 1.8 all read the files. Object modification times are
/// not recorded, so identical runs give identical bytes (golden-file regression tests).
///
/// Conventions:
/// - strings (attributes and datasets) are variable-length UTF-8, stored whole; h5py 3 reads
///   string attributes as str and string datasets as bytes (`.asstr()` for str). A string that
///   is not valid UTF-8 or contains NUL is rejected with IoError;
/// - doubles are stored as IEEE 64-bit little-endian, integers as 64-bit signed (unsigned types
///   as 64-bit unsigned); bool attributes as uint8 0/1;
/// - datasets are row-major (C order), as h5py shows them; MATLAB shows the dimensions reversed
///   (a (T, 4) dataset reads as 4 x T). Eigen's default column-major matrices must be
///   transposed or mapped row-major before writing;
/// - a dataset written with non-empty `units` carries a scalar string attribute "units"
///   ("rad", "m", "1" for dimensionless);
/// - names may be relative ("q", "trajectory/q") or absolute ("/trajectory/q"); creating a
///   group or dataset creates missing intermediate groups, like `mkdir -p`.
///
/// Lifetime: Group, Dataset and AppendableDataset objects refer to their File. File::commit()
/// and File's destructor close every object of the file (H5F_CLOSE_STRONG); objects still held
/// after that are inert: using them throws IoError, destroying them is harmless. Objects are
/// movable, not copyable; destructors never throw.
///
/// Not thread-safe: use one File from one thread. Opening a file turns off HDF5's automatic
/// error printing for the calling thread (H5Eset_auto2), since errors arrive as exceptions.
#include <hdf5.h>

#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/error.hpp"

namespace rnsim::h5 {

namespace detail {
struct FileState;
struct AppendState;

/// True for the integer types stored as HDF5 integers (not bool, not plain char).
template <class T>
inline constexpr bool is_stored_integer_v =
    std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, char>;
}  // namespace detail

/// The class of a dataset's or attribute's element type, as readers need to tell them apart.
enum class TypeClass { Integer, Float, String, Other };
/// "integer", "floating-point", "string", "other".
const char* toString(TypeClass c) noexcept;

/// What a path of a group leads to.
enum class ObjectKind { None, Group, Dataset, Other };

/// Owner of one HDF5 identifier (hid_t): file, group, dataset, dataspace, datatype, attribute
/// or property list. Closes it with the matching H5?close when destroyed; an identifier that
/// HDF5 already invalidated (e.g. by closing its file) is left alone. Never wrap predefined
/// identifiers such as H5T_NATIVE_DOUBLE.
class Handle {
 public:
  Handle() noexcept = default;
  /// Takes ownership of `id` (negative ids are stored as "no object").
  explicit Handle(hid_t id) noexcept : id_(id < 0 ? H5I_INVALID_HID : id) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(other.release()) {}
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  /// The identifier, H5I_INVALID_HID when empty.
  hid_t get() const noexcept { return id_; }
  /// True when an identifier is held and HDF5 still considers it valid.
  bool valid() const noexcept;
  /// Closes the held identifier (if still valid) and takes `id` instead.
  void reset(hid_t id = H5I_INVALID_HID) noexcept;
  /// Gives up ownership without closing; returns the identifier.
  hid_t release() noexcept;
  /// Closes now with the matching H5?close; returns its status (0 when nothing was held).
  herr_t close() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
};

/// Anything that carries attributes: a group, the file's root group, a dataset.
/// setAttribute() replaces an attribute of the same name. Attributes are for small metadata
/// (the earliest file format limits one attribute to 64 KiB; strings count only their handle).
class Object {
 public:
  /// Stores a scalar float64 attribute.
  void setAttribute(const std::string& name, double v);
  /// Stores a scalar integer attribute: int64 for signed types, uint64 for unsigned types.
  template <class T, std::enable_if_t<detail::is_stored_integer_v<T>, int> = 0>
  void setAttribute(const std::string& name, T v) {
    if constexpr (std::is_signed_v<T>)
      setIntAttribute(name, static_cast<long long>(v));
    else
      setUIntAttribute(name, static_cast<unsigned long long>(v));
  }
  /// Stores a scalar uint8 attribute, 1 for true and 0 for false.
  void setAttribute(const std::string& name, bool v);
  /// Stores a scalar variable-length UTF-8 string attribute.
  void setAttribute(const std::string& name, const std::string& v);
  /// Same as the std::string overload (keeps literals from converting to bool).
  void setAttribute(const std::string& name, const char* v);
  /// Stores a 1-D float64 attribute of v.size() elements.
  void setAttribute(const std::string& name, const std::vector<double>& v);
  /// Stores a 1-D variable-length UTF-8 string attribute of v.size() elements.
  void setAttribute(const std::string& name, const std::vector<std::string>& v);

  /// True when this object has an attribute called `name`.
  bool hasAttribute(const std::string& name) const;
  /// Reads a one-element numeric attribute, converted to double.
  double readAttributeDouble(const std::string& name) const;
  /// Reads a one-element integer attribute (floating-point attributes are rejected).
  long long readAttributeInt(const std::string& name) const;
  /// Reads a one-element integer attribute as a bool (non-zero is true).
  bool readAttributeBool(const std::string& name) const;
  /// Reads a one-element string attribute (variable- or fixed-length).
  std::string readAttributeString(const std::string& name) const;
  /// Reads a numeric attribute of any shape, flattened row-major, converted to double.
  std::vector<double> readAttributeDoubles(const std::string& name) const;
  /// Reads a string attribute of any shape, flattened row-major.
  std::vector<std::string> readAttributeStrings(const std::string& name) const;
  /// Names of this object's attributes, sorted by name.
  std::vector<std::string> attributeNames() const;
  /// The element type class of attribute `name`.
  TypeClass attributeTypeClass(const std::string& name) const;
  /// The shape of attribute `name` (empty for a scalar).
  std::vector<std::size_t> attributeDims(const std::string& name) const;

  /// Absolute path of this object inside its file ("/" for the root group).
  const std::string& objectPath() const noexcept { return path_; }

 protected:
  Object() = default;
  Object(Handle id, std::shared_ptr<detail::FileState> file, std::string path) noexcept;
  ~Object();
  Object(Object&& other) noexcept = default;
  Object& operator=(Object&& other) noexcept;

  /// The file, checked to be open; throws IoError naming `action` and `name` otherwise.
  detail::FileState& live(const char* action, const std::string& name) const;
  /// As live(), and also checked to be writable.
  detail::FileState& writable(const char* action, const std::string& name) const;
  /// Absolute path of the child `name` (absolute names are returned unchanged).
  std::string childPath(const std::string& name) const;

  Handle id_;
  std::shared_ptr<detail::FileState> file_;
  std::string path_;

 private:
  void setIntAttribute(const std::string& name, long long v);
  void setUIntAttribute(const std::string& name, unsigned long long v);
  void writeAttribute(const std::string& name, hid_t file_type, hid_t mem_type,
                      const std::vector<std::size_t>* dims, const void* buf);
  /// Opens attribute `name` for reading.
  Handle openAttribute(const std::string& name) const;
};

/// A dataset opened or just written; use it to add attributes or query its shape.
class Dataset : public Object {
 public:
  /// An empty dataset object; every use throws IoError until assigned.
  Dataset() = default;
  /// Current shape (empty for a scalar dataset).
  std::vector<std::size_t> dims() const;
  /// The element type class.
  TypeClass typeClass() const;
  /// The "units" attribute, or "" when the dataset has none.
  std::string units() const;

 private:
  friend class Group;
  Dataset(Handle id, std::shared_ptr<detail::FileState> file, std::string path) noexcept
      : Object(std::move(id), std::move(file), std::move(path)) {}
};

/// A dataset of shape (T, row_dims...) whose first dimension is unlimited, chunked with
/// chunk_rows rows per chunk, grown one row at a time (Group::createAppendable); or of a number
/// of rows T fixed at creation, contiguous, filled row by row (Group::createFixedRows). Rows are buffered in memory and written a
/// whole chunk at a time (H5Dset_extent + one H5Dwrite); flush() writes a partial chunk, and
/// File::commit() (or destroying this object) flushes what is left. Once created, append() and
/// appendRows() allocate nothing: the row buffer and the file/memory dataspaces are reused.
/// A failed write makes every later append() and File::commit() throw.
class AppendableDataset {
 public:
  /// An empty object; every use throws IoError until assigned.
  AppendableDataset() = default;
  /// Flushes buffered rows; a failure there is reported by File::commit().
  ~AppendableDataset();
  AppendableDataset(AppendableDataset&& other) noexcept = default;
  AppendableDataset& operator=(AppendableDataset&& other) noexcept;
  AppendableDataset(const AppendableDataset&) = delete;
  AppendableDataset& operator=(const AppendableDataset&) = delete;

  /// Appends one row of rowSize() doubles, laid out row-major as row_dims.
  void append(const double* row);
  /// Appends n rows stored contiguously (n * rowSize() doubles).
  void appendRows(const double* rows, std::size_t n);
  /// Writes the buffered rows to the file now.
  void flush();
  /// Rows appended so far, buffered ones included.
  std::size_t rows() const noexcept;
  /// Doubles per row: the product of row_dims (1 for a scalar row).
  std::size_t rowSize() const noexcept;
  /// Absolute path of the dataset inside its file.
  const std::string& objectPath() const noexcept;

 private:
  friend class Group;
  AppendableDataset(std::shared_ptr<detail::FileState> file,
                    std::shared_ptr<detail::AppendState> impl) noexcept;
  /// Flushes (errors deferred to commit) and unregisters from the file.
  void detach() noexcept;

  std::shared_ptr<detail::FileState> file_;
  std::shared_ptr<detail::AppendState> impl_;
};

/// A group of an HDF5 file; also the base of File (the root group "/").
class Group : public Object {
 public:
  /// An empty group object; every use throws IoError until assigned.
  Group() = default;

  /// Creates group `name` and any missing intermediate groups ("a/b" creates a, then b).
  /// Throws IoError if `name` itself already exists.
  Group createGroup(const std::string& name);
  /// Opens the existing group `name` (nested paths allowed).
  Group openGroup(const std::string& name) const;
  /// Copies group `source` (of any open file; a File copies its root), with everything in it and
  /// its attributes, as the new child `name` of this group (H5Ocopy). Throws IoError if `name`
  /// exists.
  void copyGroup(const Group& source, const std::string& name);
  /// True when `name` (nested paths allowed) leads to an existing object; false, not an error,
  /// when any component along the way is missing.
  bool exists(const std::string& name) const;
  /// What `name` leads to: ObjectKind::None when it does not exist (as exists()).
  ObjectKind kindOf(const std::string& name) const;
  /// Names of the links (groups, datasets) directly in this group, sorted by name.
  std::vector<std::string> childNames() const;
  /// Opens the existing dataset `name`.
  Dataset openDataset(const std::string& name) const;

  /// Writes a float64 dataset of shape `dims` (row-major; empty dims is a scalar) from
  /// prod(dims) doubles at `data`. Adds the "units" attribute when `units` is non-empty.
  /// Datasets written whole (this, the integer and string overloads, writeString) are contiguous,
  /// made with HDF5's default creation list.
  Dataset writeDataset(const std::string& name, const double* data,
                       const std::vector<std::size_t>& dims, const std::string& units = "");
  /// Writes an integer dataset of shape `dims` from prod(dims) values at `data`, stored as
  /// int64 (signed T) or uint64 (unsigned T).
  template <class T, std::enable_if_t<detail::is_stored_integer_v<T>, int> = 0>
  Dataset writeDataset(const std::string& name, const T* data, const std::vector<std::size_t>& dims,
                       const std::string& units = "") {
    return writeIntegers(name, data, sizeof(T), std::is_signed_v<T>, dims, units);
  }
  /// Writes a 1-D variable-length UTF-8 string dataset.
  Dataset writeDataset(const std::string& name, const std::vector<std::string>& strings);
  /// Writes a scalar variable-length UTF-8 string dataset (e.g. the URDF text).
  Dataset writeString(const std::string& name, const std::string& text);
  /// Creates an empty appendable float64 dataset of shape (0, row_dims...), maxshape
  /// (unlimited, row_dims...), chunks of (chunk_rows, row_dims...). Adds "units" when non-empty.
  /// With integers, the file stores 64-bit integers (rows are still appended as doubles, which
  /// must hold whole numbers; HDF5 converts them when the rows are written).
  AppendableDataset createAppendable(const std::string& name,
                                     const std::vector<std::size_t>& row_dims,
                                     const std::string& units = "", std::size_t chunk_rows = 256,
                                     bool integers = false);
  /// As createAppendable, for a dataset whose number of rows is known when it is created (the
  /// samples of a finished run kept in memory): shape (rows, row_dims...), fixed, stored
  /// contiguous with exactly its size (no chunk index, no unfilled tail of a last chunk). Rows
  /// are buffered (up to kFixedRowsBufferBytes) and written one buffer per H5Dwrite. Appending a
  /// row beyond `rows` throws IoError, and so does File::commit() when fewer were appended.
  /// Readers see the same array as an appendable dataset's (h5py: maxshape and chunks differ).
  AppendableDataset createFixedRows(const std::string& name, const std::vector<std::size_t>& row_dims,
                                    std::size_t rows, const std::string& units = "",
                                    bool integers = false);
  /// The row buffer of createFixedRows: at most this many bytes (and at least one row).
  static constexpr std::size_t kFixedRowsBufferBytes = std::size_t{1} << 20;

  /// Reads a numeric dataset, converted to double, flattened row-major; its shape goes to *dims.
  /// Every read of a dataset first checks that the file holds its data: a shape larger than the
  /// dataset's storage (a damaged or hand-edited file, whose reading would allocate what its
  /// header claims) throws IoError, before anything is allocated.
  std::vector<double> readDoubles(const std::string& name,
                                  std::vector<std::size_t>* dims = nullptr) const;
  /// Reads an integer dataset, flattened row-major; its shape goes to *dims.
  std::vector<long long> readInts(const std::string& name,
                                  std::vector<std::size_t>* dims = nullptr) const;
  /// Reads a one-element string dataset (variable- or fixed-length).
  std::string readString(const std::string& name) const;
  /// Reads a string dataset of any shape, flattened row-major.
  std::vector<std::string> readStrings(const std::string& name) const;

 protected:
  Group(Handle id, std::shared_ptr<detail::FileState> file, std::string path) noexcept
      : Object(std::move(id), std::move(file), std::move(path)) {}

 private:
  Dataset writeIntegers(const std::string& name, const void* data, std::size_t size, bool is_signed,
                        const std::vector<std::size_t>& dims, const std::string& units);
  /// `converts`: whether HDF5 converts between mem_type and file_type (told by the caller, which
  /// knows the types, rather than asked of HDF5 for each dataset)
  Dataset writeData(const std::string& name, hid_t file_type, hid_t mem_type, bool converts,
                    const std::vector<std::size_t>* dims, const void* buf, const std::string& units);
  /// createAppendable (fixed_rows < 0) and createFixedRows (fixed_rows >= 0).
  AppendableDataset createRows(const std::string& name, const std::vector<std::size_t>& row_dims,
                               const std::string& units, std::size_t chunk_rows, bool integers,
                               long long fixed_rows);
};

/// An HDF5 file: its root group plus the temp-then-rename life cycle.
class File : public Group {
 public:
  /// Creates a new file that will appear as `final_path` at commit(). Until then it is written
  /// as "<final_path>.part-<pid>-<n>" in the same directory (so the rename is atomic); an
  /// existing file at final_path is replaced only at commit(). Throws IoError naming the path.
  static File create(const std::string& final_path);
  /// Opens an existing HDF5 file read-only; throws IoError naming the path when it is missing
  /// or not HDF5.
  static File openReadOnly(const std::string& path);

  /// An empty file object; every use throws IoError until assigned.
  File() = default;
  /// Without commit(), closes the file and removes the temporary file. Never throws.
  ~File();
  File(File&& other) noexcept = default;
  File& operator=(File&& other) noexcept;

  /// Flushes every appendable dataset, closes every object of the file, syncs it to disk and
  /// renames the temporary file to the final path. Afterwards the File and all its objects are
  /// closed (using them throws IoError). On failure the temporary file is removed at
  /// destruction and the final path is untouched.
  void commit();
  /// The final path (for read-only files, the path opened).
  const std::string& path() const noexcept;
  /// True once commit() succeeded.
  bool committed() const noexcept;

 private:
  File(Handle root, std::shared_ptr<detail::FileState> state) noexcept;
  /// Closes without committing and removes the temporary file. Never throws.
  void abandon() noexcept;

  // owns the life cycle; Group::file_ only refers to it (so slicing a File cannot leak it)
  std::shared_ptr<detail::FileState> owner_;
};

/// Fault injection for tests of the error path of a full disk, where no small filesystem can be
/// mounted: after `writes` more low-level writes to files made by File::create (0: the next one),
/// every such write fails with ENOSPC, as on a full disk, until called with a negative value
/// (off, the default). Process-wide.
namespace testing {
void failWritesAfter(long long writes) noexcept;
/// Low-level writes to files made by File::create so far in this process (all files).
long long driverWrites() noexcept;
}  // namespace testing

}  // namespace rnsim::h5
