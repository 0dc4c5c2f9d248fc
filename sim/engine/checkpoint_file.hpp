#pragma once
// The container of a checkpoint (docs/checkpoints.md): a 32-byte header (magic, format version,
// payload length, FNV-1a 64 checksum of the payload) and a payload of named, typed arrays.
// Named fields let a reader check every field it needs and report the one that is missing or
// has the wrong length. Written atomically: a temporary file, fsync, rename, fsync of the folder.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace mm::sim {

// FNV-1a, 64 bits: a checksum of the payload (and of a scene's contents), not a cryptographic hash.
std::uint64_t fnv1a64(const void* data, std::size_t bytes, std::uint64_t seed = 0xcbf29ce484222325ull);

enum class FieldType : std::uint8_t { i64 = 1, u64 = 2, f64 = 3, u32 = 4, u8 = 5 };

template <class T> constexpr FieldType field_type_of();
template <> constexpr FieldType field_type_of<std::int64_t>() { return FieldType::i64; }
template <> constexpr FieldType field_type_of<std::uint64_t>() { return FieldType::u64; }
template <> constexpr FieldType field_type_of<double>() { return FieldType::f64; }
template <> constexpr FieldType field_type_of<std::uint32_t>() { return FieldType::u32; }
template <> constexpr FieldType field_type_of<std::uint8_t>() { return FieldType::u8; }

// Streams the fields to DIR/checkpoint.tmp as they are put (a 1 MB buffer gathers the small
// ones): a checkpoint of 1e6 particles is ~400 MB, which a payload held in memory would add to
// the run's peak. The header (length, checksum) is written last, at commit.
class CheckpointWriter {
 public:
  // `file` is the checkpoint to replace at commit; the temporary sits beside it.
  explicit CheckpointWriter(const std::filesystem::path& file);
  ~CheckpointWriter();  // without a commit: removes checkpoint.tmp, `file` stays as it was
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  template <class T> void put(const std::string& name, const std::vector<T>& values) {
    put_raw(name, field_type_of<T>(), values.size(), values.data(), sizeof(T));
  }
  template <class T> void put(const std::string& name, T value) {
    put_raw(name, field_type_of<T>(), 1, &value, sizeof(T));
  }
  // Writes the header, fsyncs checkpoint.tmp, renames it to `file`, fsyncs the folder: `file` is
  // at every moment either the previous checkpoint or this one, complete.
  void commit();
  std::size_t payload_bytes() const { return payload_bytes_; }

 private:
  void put_raw(const std::string& name, FieldType type, std::uint64_t count, const void* data,
               std::size_t element_size);
  void append(const void* data, std::size_t bytes);  // to the payload: checksum, buffer or file
  void flush_buffer();
  std::filesystem::path file_, dir_, tmp_;
  int fd_ = -1;
  std::vector<char> buffer_;
  std::uint64_t payload_bytes_ = 0;
  std::uint64_t checksum_;
};

class CheckpointReader {
 public:
  // Reads and checks the whole file: magic, version, length (truncation) and checksum.
  explicit CheckpointReader(const std::filesystem::path& file);

  template <class T> std::vector<T> array(const std::string& name) const {
    const Field& f = field(name, field_type_of<T>());
    std::vector<T> v(f.count);
    if (f.count) std::memcpy(v.data(), f.data, f.count * sizeof(T));
    return v;
  }
  // An array that must have `count` elements.
  template <class T> std::vector<T> array(const std::string& name, std::size_t count) const {
    std::vector<T> v = array<T>(name);
    if (v.size() != count) wrong_length(name, v.size(), count);
    return v;
  }
  template <class T> T scalar(const std::string& name) const { return array<T>(name, 1)[0]; }
  bool has(const std::string& name) const { return fields_.count(name) != 0; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  struct Field {
    FieldType type;
    std::uint64_t count;
    const char* data;
  };
  const Field& field(const std::string& name, FieldType type) const;
  [[noreturn]] void wrong_length(const std::string& name, std::size_t got, std::size_t want) const;
  std::string path_;
  std::vector<char> bytes_;
  std::map<std::string, Field> fields_;
};

}  // namespace mm::sim
