#include "data/schema.hpp"

#include <cstring>

namespace efference::data::schema {

hid_t file_type(Type t) {
  switch (t) {
    case Type::U8:
      return H5T_STD_U8LE;
    case Type::I32:
      return H5T_STD_I32LE;
    case Type::F32:
      return H5T_IEEE_F32LE;
    case Type::F64:
      return H5T_IEEE_F64LE;
  }
  return H5I_INVALID_HID;
}

hid_t mem_type(Type t) {
  switch (t) {
    case Type::U8:
      return H5T_NATIVE_UINT8;
    case Type::I32:
      return H5T_NATIVE_INT32;
    case Type::F32:
      return H5T_NATIVE_FLOAT;
    case Type::F64:
      return H5T_NATIVE_DOUBLE;
  }
  return H5I_INVALID_HID;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::U8:
      return 1;
    case Type::I32:
    case Type::F32:
      return 4;
    case Type::F64:
      return 8;
  }
  return 0;
}

const char* type_name(Type t) {
  switch (t) {
    case Type::U8:
      return "uint8";
    case Type::I32:
      return "int32";
    case Type::F32:
      return "float32";
    case Type::F64:
      return "float64";
  }
  return "?";
}

const std::vector<Field>& sample_fields() {
  static const std::vector<Field> f = {
      {"image", Type::U8, {kImage, kImage}},
      {"image_hi", Type::U8, {}, true},
      {"joints", Type::F32, {kJoints}},
      {"commands", Type::F32, {kJoints}},
      {"flow", Type::F32, {kImage, kImage}},
      {"time", Type::F64, {}},
      {"marker_visible", Type::F32, {kMarkers}},
      {"source", Type::U8, {kImage, kImage}},
      {"episode", Type::I32, {}},
      {"flow_true", Type::F32, {kImage, kImage, 2}, false, true},
      {"flow_true_valid", Type::U8, {kImage, kImage}, false, true},
      {"flow_direction", Type::F32, {kImage, kImage}, false, false, true},
  };
  return f;
}

std::vector<hsize_t> dims(const Field& f, int hi_w, int hi_h) {
  if (f.hi) return {static_cast<hsize_t>(hi_h), static_cast<hsize_t>(hi_w)};
  return f.shape;
}

std::size_t values_per_sample(const Field& f, int hi_w, int hi_h) {
  std::size_t n = 1;
  for (hsize_t d : dims(f, hi_w, hi_h)) n *= d;
  return n;
}

namespace {
template <class S, class Fn>
auto visit(S& s, const Field& f, Fn&& fn) {
  const std::string n = f.name;
  if (n == "image") return fn(s.image);
  if (n == "image_hi") return fn(s.image_hi);
  if (n == "joints") return fn(s.joints);
  if (n == "commands") return fn(s.commands);
  if (n == "flow") return fn(s.flow);
  if (n == "time") return fn(s.time);
  if (n == "marker_visible") return fn(s.marker_visible);
  if (n == "source") return fn(s.source);
  if (n == "flow_true") return fn(s.flow_true);
  if (n == "flow_true_valid") return fn(s.flow_true_valid);
  if (n == "flow_direction") return fn(s.flow_direction);
  return fn(s.episode);
}
}  // namespace

void* data(Samples& s, const Field& f) {
  return visit(s, f, [](auto& v) { return static_cast<void*>(v.data()); });
}
const void* data(const Samples& s, const Field& f) {
  return visit(s, f, [](const auto& v) { return static_cast<const void*>(v.data()); });
}
std::size_t byte_size(const Samples& s, const Field& f) {
  return visit(s, f, [](const auto& v) { return v.size() * sizeof(v[0]); });
}
void resize_field(Samples& s, const Field& f, std::size_t values) {
  visit(s, f, [values](auto& v) { v.resize(values); });
}

}  // namespace efference::data::schema
