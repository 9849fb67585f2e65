#pragma once
// Small RAII owners for HDF5 C handles and the helpers the writer and reader share. HDF5
// reports errors through negative return values; check() turns them into our exceptions
// naming the file and the object, with HDF5's own error printing silenced.
#include <hdf5.h>

#include <string>
#include <utility>

namespace efference::data::h5 {

// Turns off HDF5's automatic error stack printing (per thread in thread-safe builds, so
// it is called at every entry point).
void silence_errors();

// Owns one hid_t and closes it with the function matching its kind.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  // Closes now and reports failure (a file's close is where buffered data is flushed).
  herr_t close() {
    herr_t rc = 0;
    if (id_ >= 0 && closer_) rc = closer_(id_);
    id_ = H5I_INVALID_HID;
    return rc;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

enum class Kind { Io, Input };

// Throws IoError or InputError "<file>: <object>: <what>" if id < 0 (or rc < 0), with what
// HDF5's error stack names as the cause: a Fletcher32 checksum that does not match (an
// InputError that says so); no memory, or no descriptor, left (a ResourceError: the file is
// not at fault); a full disk (an IoError that says so).
hid_t check(hid_t id, Kind kind, const std::string& file, const std::string& object,
            const std::string& what);
void check_rc(herr_t rc, Kind kind, const std::string& file, const std::string& object,
              const std::string& what);

inline Handle file(hid_t id) { return Handle(id, H5Fclose); }
inline Handle group(hid_t id) { return Handle(id, H5Gclose); }
inline Handle dataset(hid_t id) { return Handle(id, H5Dclose); }
inline Handle dataspace(hid_t id) { return Handle(id, H5Sclose); }
inline Handle datatype(hid_t id) { return Handle(id, H5Tclose); }
inline Handle plist(hid_t id) { return Handle(id, H5Pclose); }
inline Handle attribute(hid_t id) { return Handle(id, H5Aclose); }

// Variable-length UTF-8 string type (h5py reads it as str).
Handle vlen_string_type();

}  // namespace efference::data::h5
