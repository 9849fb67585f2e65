#include "train/checkpoint.hpp"

#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

namespace efference::train {

namespace {

constexpr char kMagic[8] = {'E', 'F', 'F', 'C', 'K', 'P', 'T', '\n'};
constexpr std::uint32_t kByteOrder = 0x01020304;
constexpr std::size_t kHeader = 8 + 4 + 4 + 8;

class Writer {
 public:
  template <class T>
  void pod(T x) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&x);
    buf.append(p, sizeof x);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf += s;
  }
  void floats(const std::vector<float>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
  }
  std::string buf;
};

class Reader {
 public:
  Reader(const std::string& path, const char* data, std::size_t size)
      : path_(path), p_(data), end_(data + size) {}
  template <class T>
  T pod() {
    need(sizeof(T));
    T x;
    std::memcpy(&x, p_, sizeof x);
    p_ += sizeof x;
    return x;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s(p_, n);
    p_ += n;
    return s;
  }
  std::vector<float> floats() {
    const auto n = pod<std::uint64_t>();
    if (n > static_cast<std::uint64_t>(end_ - p_) / sizeof(float)) bad("array longer than file");
    std::vector<float> v(n);
    // An empty array (a weights-only checkpoint's moments) has no data() to copy into.
    if (n > 0) std::memcpy(v.data(), p_, n * sizeof(float));
    p_ += n * sizeof(float);
    return v;
  }
  bool done() const { return p_ == end_; }
  [[noreturn]] void bad(const std::string& what) const {
    throw InputError("checkpoint " + path_ + ": " + what);
  }

 private:
  void need(std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(end_ - p_)) bad("payload ends inside a field (corrupt)");
  }
  std::string path_;
  const char* p_;
  const char* end_;
};

std::int32_t experiment_number(const std::string& id) {
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(id, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != id.size() || std::to_string(v) != id)
    throw std::invalid_argument("checkpoint: metrics row of experiment '" + id +
                                "' (a checkpoint holds numbered experiments)");
  return v;
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  Writer w;
  w.str(c.config_hash);
  w.pod(c.run_seed);
  w.pod(c.layout_hash);
  w.pod<std::int32_t>(c.experiment);
  w.pod<std::int32_t>(c.run);
  w.pod<std::int32_t>(c.phase);
  w.pod<std::int32_t>(c.epoch);
  w.pod(c.adam_step);
  w.pod(c.lr);
  w.pod(c.beta1);
  w.pod(c.beta2);
  w.pod(c.eps);
  w.floats(c.params);
  w.floats(c.m);
  w.floats(c.v);
  w.pod<std::uint64_t>(c.metrics.size());
  for (const auto& r : c.metrics) {
    // A run's rows carry its experiment number (the file format predates text ids).
    w.pod<std::int32_t>(experiment_number(r.experiment));
    w.pod<std::int32_t>(r.phase);
    w.pod<std::int32_t>(r.run);
    w.pod<std::int32_t>(r.epoch);
    w.str(r.condition);
    w.str(r.metric);
    w.pod(r.value);
  }
  Writer file;
  file.buf.append(kMagic, sizeof kMagic);
  file.pod(kCheckpointVersion);
  file.pod(kByteOrder);
  file.pod<std::uint64_t>(w.buf.size());
  file.buf += w.buf;
  file.pod(fnv1a(w.buf));
  write_file_atomic(path, file.buf);
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string name = path.string();
  const std::string bytes = read_file(path);
  Reader head(name, bytes.data(), bytes.size());
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    head.bad("not an efference checkpoint (bad magic)");
  std::uint32_t version = 0, order = 0;
  std::uint64_t payload = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&order, bytes.data() + 12, 4);
  std::memcpy(&payload, bytes.data() + 16, 8);
  if (order != kByteOrder) head.bad("written on a host with another byte order");
  if (version != kCheckpointVersion)
    head.bad("format version " + std::to_string(version) + ", expected " +
             std::to_string(kCheckpointVersion));
  const std::uint64_t expected = kHeader + payload + 8;
  if (payload > bytes.size() || bytes.size() != expected)
    head.bad("truncated or padded: " + std::to_string(bytes.size()) + " bytes, header says " +
             std::to_string(kHeader + payload + 8));
  const std::string_view body(bytes.data() + kHeader, payload);
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + kHeader + payload, 8);
  if (sum != fnv1a(body)) head.bad("checksum mismatch (corrupt file)");

  Reader r(name, body.data(), body.size());
  Checkpoint c;
  c.config_hash = r.str();
  c.run_seed = r.pod<std::uint64_t>();
  c.layout_hash = r.pod<std::uint64_t>();
  c.experiment = r.pod<std::int32_t>();
  c.run = r.pod<std::int32_t>();
  c.phase = r.pod<std::int32_t>();
  c.epoch = r.pod<std::int32_t>();
  c.adam_step = r.pod<std::uint64_t>();
  c.lr = r.pod<double>();
  c.beta1 = r.pod<double>();
  c.beta2 = r.pod<double>();
  c.eps = r.pod<double>();
  c.params = r.floats();
  c.m = r.floats();
  c.v = r.floats();
  const auto rows = r.pod<std::uint64_t>();
  for (std::uint64_t i = 0; i < rows; ++i) {
    MetricRow m;
    m.experiment = std::to_string(r.pod<std::int32_t>());
    m.phase = r.pod<std::int32_t>();
    m.run = r.pod<std::int32_t>();
    m.epoch = r.pod<std::int32_t>();
    m.condition = r.str();
    m.metric = r.str();
    m.value = r.pod<double>();
    c.metrics.push_back(std::move(m));
  }
  if (!r.done()) r.bad("trailing bytes in payload");
  // Weights alone (an epoch's, epoch_weights_path) carry no moments.
  const bool weights_only = c.m.empty() && c.v.empty();
  if (!weights_only && (c.m.size() != c.params.size() || c.v.size() != c.params.size()))
    r.bad("Adam moments and parameters differ in size");
  return c;
}

}  // namespace efference::train
