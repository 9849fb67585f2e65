#pragma once
// The /samples/* fields as a table, so the writer, the reader and their checks cannot
// drift apart. datasets/SCHEMA.md documents the same table for people.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "data/dataset.hpp"

namespace efference::data::schema {

enum class Type { U8, I32, F32, F64 };

struct Field {
  const char* name;  // under /samples
  Type type;
  std::vector<hsize_t> shape;  // per sample; {kHi, kHi} marks the detection resolution
  bool hi = false;             // shape is (H,W) of the detection image
  bool flow_true = false;      // present only in files with DatasetInfo::flow_true
  bool direction = false;      // present only in files with DatasetInfo::flow_direction
};

// The file (little-endian standard) and memory (native) HDF5 types of `t`.
hid_t file_type(Type t);
hid_t mem_type(Type t);
std::size_t type_size(Type t);
const char* type_name(Type t);

// All fields of /samples in schema order (those a file holds: see Field::flow_true).
const std::vector<Field>& sample_fields();

// Whether a file described by `info` holds f.
inline bool present(const Field& f, const DatasetInfo& info) {
  return (!f.flow_true || info.flow_true) && (!f.direction || info.flow_direction);
}

// Per-sample dims with the detection resolution filled in.
std::vector<hsize_t> dims(const Field& f, int hi_w, int hi_h);
std::size_t values_per_sample(const Field& f, int hi_w, int hi_h);

// The vector of `s` that holds field `f` (bytes); size in bytes via the second form.
void* data(Samples& s, const Field& f);
const void* data(const Samples& s, const Field& f);
std::size_t byte_size(const Samples& s, const Field& f);
void resize_field(Samples& s, const Field& f, std::size_t values);

}  // namespace efference::data::schema
